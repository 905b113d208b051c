# Renders report.html in headless Chromium and checks the DOM it builds (dgeval report test).
# -DHTML=report.html -DDGEVAL=path/to/dgeval -DSUN=dataset -DPRED=cv_sun.csv, run in the work folder.
# Chromium's own stderr noise (GPU, dbus, fontconfig) is captured here and shown only on failure.
cmake_minimum_required(VERSION 3.25)
find_program(CHROMIUM NAMES chromium chromium-browser REQUIRED)
get_filename_component(html "${HTML}" ABSOLUTE)
set(flags --headless --no-sandbox --disable-gpu --no-first-run --user-data-dir=${CMAKE_CURRENT_BINARY_DIR}/chromium-profile)
execute_process(COMMAND ${CHROMIUM} ${flags} --dump-dom "file://${html}"
  RESULT_VARIABLE rc OUTPUT_VARIABLE dom ERROR_VARIABLE noise TIMEOUT 120)
if(NOT rc EQUAL 0 OR dom STREQUAL "")
  message(FATAL_ERROR "chromium --dump-dom failed (${rc}):\n${noise}")
endif()
file(WRITE dom.html "${dom}")
execute_process(COMMAND ${CHROMIUM} ${flags} --screenshot=${CMAKE_CURRENT_BINARY_DIR}/report.png --window-size=1280,2400
  "file://${html}" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE noise TIMEOUT 120)
if(NOT rc EQUAL 0 OR NOT EXISTS report.png)
  message(FATAL_ERROR "chromium --screenshot failed (${rc}):\n${noise}")
endif()
file(READ report.png magic LIMIT 8 HEX)
message(STATUS "screenshot magic ${magic}")

# The ADE of the run as dgeval --ade computes it (CSV, full precision), independently of the report.
execute_process(COMMAND ${DGEVAL} --ade --dataset ${SUN} --pred ${PRED} --format csv
  OUTPUT_VARIABLE csv RESULT_VARIABLE rc)
string(REGEX MATCH "\nall,([0-9.]+)," m "${csv}")
set(ade "${CMAKE_MATCH_1}")
if(NOT rc EQUAL 0 OR ade STREQUAL "")
  message(FATAL_ERROR "dgeval --ade failed: ${csv}")
endif()

set(missing "")
foreach(needle
    "<table class=\"compare\" id=\"compare-ade\">" "<table class=\"compare\" id=\"compare-fde\">"
    "<table class=\"domains\" id=\"run-0\">" "<table class=\"diagnostics\" id=\"diagnostics\">"
    "<figure id=\"fig-horizon\"><img" "src=\"data:image/png;base64,iVBORw0KGgo"
    "data-value=\"${ade}\"" "<section class=\"dataset\" id=\"dataset-0\">" "<section class=\"run\" id=\"config-0\">")
  string(FIND "${dom}" "${needle}" at)
  if(at EQUAL -1)
    string(APPEND missing "  ${needle}\n")
  else()
    message(STATUS "found ${needle}")
  endif()
endforeach()
# No external resource: every src/href is a data: URI or a fragment.
string(REGEX MATCH "(src|href)=\"(https?|//)[^\"]*\"" ext "${dom}")
if(ext)
  string(APPEND missing "  (an external URL: ${ext})\n")
endif()
if(missing)
  message(FATAL_ERROR "the rendered DOM lacks:\n${missing}")
endif()
string(REGEX MATCHALL "<table " tables "${dom}")
list(LENGTH tables n)
message(STATUS "tables ${n}; ADE ${ade}")
