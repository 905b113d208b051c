# cmake -DEXE=TOOL -DOUT=FILE -P write_completion.cmake: FILE = `TOOL --completion bash`
# (tools/CMakeLists.txt), failing on a non-zero exit or an empty script.
execute_process(COMMAND ${EXE} --completion bash RESULT_VARIABLE rc OUTPUT_VARIABLE script ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT script MATCHES "complete -F ")
  message(FATAL_ERROR "${EXE} --completion bash failed (exit ${rc}): ${err}")
endif()
file(WRITE ${OUT} "${script}")
