# Every installed program as a user meets it: --version prints "<program> <project version>" and
# --help succeeds; each has its man page when help2man is installed.
get_property(installed GLOBAL PROPERTY COMPASS_INSTALLED_PROGRAMS)
set(programs)
foreach(p IN LISTS installed)
  if(NOT p STREQUAL "man-pages")
    list(APPEND programs ${p})
  endif()
endforeach()
list(JOIN programs "," program_list)
compass_gtest(NAME test_program_cli SOURCES test_program_cli.cpp LIBS compass_version LABELS unit)
target_compile_definitions(test_program_cli PRIVATE COMPASS_PROGRAMS="${program_list}"
  COMPASS_MAN_DIR="${CMAKE_BINARY_DIR}/man" COMPASS_HAVE_MAN_PAGES=$<IF:$<TARGET_EXISTS:man-pages>,1,0>)
if(programs)
  add_dependencies(test_program_cli ${programs})
endif()
if(TARGET man-pages)
  add_dependencies(test_program_cli man-pages)
endif()
