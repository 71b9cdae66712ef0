# compass_add_child_dirs([EXCEPT name...]): add every direct child folder that has a
# CMakeLists.txt, so a new client or test module is one new folder and no shared file to edit.
# EXCEPT names folders that are added some other way (the fuzz targets, in a fuzz build only).
function(compass_add_child_dirs)
  cmake_parse_arguments(arg "" "" "EXCEPT" ${ARGN})
  file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT children)
  foreach(child IN LISTS children)
    if(child IN_LIST arg_EXCEPT)
      continue()
    endif()
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()
