# compass-web tests: Node scripts driving the real programs (compassd --simulate, compass-web,
# compass-echo) and, for the page, the system's Chromium through Playwright. run.sh installs
# playwright-core (committed lock file) and promtool into the build tree first.
foreach(script IN ITEMS browser_e2e server_e2e)
  add_test(NAME test_web_${script} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${script}.mjs
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(test_web_${script} PROPERTIES LABELS integration TIMEOUT 400
    ENVIRONMENT "COMPASS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;WEB_TEST_DEPS=${CMAKE_BINARY_DIR}/web-test-deps;WEB_TEST_ARTIFACTS=${CMAKE_BINARY_DIR}/test-artifacts/web")
endforeach()
# Figures, not pass/fail on speed: page frames per second and main-thread share, compass-web's CPU.
add_test(NAME bench_web_fleet COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh bench_fleet.mjs WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(bench_web_fleet PROPERTIES LABELS bench TIMEOUT 600
  ENVIRONMENT "COMPASS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;WEB_TEST_DEPS=${CMAKE_BINARY_DIR}/web-test-deps;WEB_TEST_ARTIFACTS=${CMAKE_BINARY_DIR}/test-artifacts/web")
