# Man pages: docs/<tool>.md -> <tool>.1 with pandoc at build time, installed to man1 (`man
# dgconvert` after `cmake --install` or the .deb). Without pandoc they are skipped, not an error.
find_program(PANDOC_EXECUTABLE pandoc)
if(NOT PANDOC_EXECUTABLE)
  message(STATUS "dgkit: man pages skipped: pandoc not found (Debian: pandoc)")
  return()
endif()
set(_pages "")
foreach(t IN LISTS DGKIT_TOOLS)
  set(page ${PROJECT_BINARY_DIR}/man/${t}.1)
  # man.lua: the page's first heading gives way to the title TOOL(1); NAME, SYNOPSIS, ... sections.
  add_custom_command(OUTPUT ${page}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/man
    COMMAND ${PANDOC_EXECUTABLE} -s -t man --lua-filter ${CMAKE_CURRENT_SOURCE_DIR}/man.lua -M title=${t} -M section=1
      "-M" "header=dgkit manual" "-M" "footer=dgkit ${PROJECT_VERSION}" -M date= ${CMAKE_CURRENT_SOURCE_DIR}/${t}.md -o ${page}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.md ${CMAKE_CURRENT_SOURCE_DIR}/man.lua
    COMMENT "man page ${t}.1" VERBATIM)
  list(APPEND _pages ${page})
endforeach()
add_custom_target(dgkit_man ALL DEPENDS ${_pages})
install(FILES ${_pages} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT tools)
set(DGKIT_MAN_PAGES ${_pages} PARENT_SCOPE)
