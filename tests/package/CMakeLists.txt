# tools/package-test.sh as CTest tests (label package): the .debs made from this build (cpack),
# then installed into a fresh Debian 12 chroot. Needs root and, for a cold cache, the Debian
# mirror; not part of the default run: configure with -DCOMPASS_PACKAGE_TEST=ON, build, then
# `ctest --test-dir build -L package`.
option(COMPASS_PACKAGE_TEST "Register the Debian package install test (label package)" OFF)
if(COMPASS_PACKAGE_TEST)
  add_test(NAME package_debs COMMAND ${CMAKE_CPACK_COMMAND} --config ${CMAKE_BINARY_DIR}/CPackConfig.cmake
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(package_debs PROPERTIES LABELS package TIMEOUT 600 FIXTURES_SETUP compass_debs RUN_SERIAL TRUE)
  add_test(NAME package_test COMMAND bash ${CMAKE_SOURCE_DIR}/tools/package-test.sh ${CMAKE_BINARY_DIR})
  # Cold (debootstrap from the mirror) it took 15 minutes here; warm about 2.
  set_tests_properties(package_test PROPERTIES LABELS package TIMEOUT 2400 SKIP_RETURN_CODE 77
                       FIXTURES_REQUIRED compass_debs RUN_SERIAL TRUE)
endif()
