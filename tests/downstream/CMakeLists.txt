# Downstream examples: built against a staged install of libcompass-dev only and run against
# compassd --simulate 1 on loopback (build_and_run.sh; tools/package-test.sh runs it on the .debs).
# Not in a sanitizer build: its staged library is instrumented, and a downstream program is not.
if(NOT COMPASS_SANITIZE)
  add_test(NAME test_downstream COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/build_and_run.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(test_downstream PROPERTIES LABELS integration TIMEOUT 240)
endif()
