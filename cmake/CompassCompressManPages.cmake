# CPack pre-build script: Debian ships man pages gzipped (-9n: maximal, reproducible), whoever
# installed them. Runs on the staged trees of every component before the .debs are made.
file(GLOB_RECURSE files "${CPACK_TEMPORARY_DIRECTORY}/*")
foreach(page IN LISTS files)
  if(NOT page MATCHES "/share/man/man[0-9]/[^/]+$" OR page MATCHES "\\.gz$")
    continue()
  endif()
  execute_process(COMMAND gzip -9nf "${page}" RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "gzip ${page} failed: ${rc}")
  endif()
endforeach()
