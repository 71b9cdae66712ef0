# Integration tests: the real executables (compass-sim, compassd, compass-replay, compass-echo,
# compass-ctl) as child processes, DDS on loopback only.
set(compass_integration_programs compassd compass-sim compass-echo compass-replay compass-ctl)
compass_gtest(NAME test_compassd_e2e SOURCES test_compassd_e2e.cpp LIBS compass_bridge LABELS integration TIMEOUT 120)
add_dependencies(test_compassd_e2e ${compass_integration_programs})
set_property(TEST test_compassd_e2e APPEND PROPERTY ENVIRONMENT "CYCLONEDDS_URI=file://${CMAKE_SOURCE_DIR}/deploy/cyclonedds/loopback.xml")
compass_gtest(NAME test_compassd_frame SOURCES test_compassd_frame.cpp LIBS compass_bridge LABELS integration TIMEOUT 120)
add_dependencies(test_compassd_frame ${compass_integration_programs})
compass_gtest(NAME test_compassd_faults SOURCES test_compassd_faults.cpp LIBS compass_bridge LABELS integration TIMEOUT 120)
add_dependencies(test_compassd_faults ${compass_integration_programs})
compass_gtest(NAME test_compassd_sigstop SOURCES test_compassd_sigstop.cpp LIBS compass_bridge LABELS integration TIMEOUT 120)
add_dependencies(test_compassd_sigstop ${compass_integration_programs})
compass_gtest(NAME test_compassd_cli SOURCES test_compassd_cli.cpp LABELS integration TIMEOUT 60)
add_dependencies(test_compassd_cli compassd)
compass_gtest(NAME test_replay_hostile SOURCES test_replay_hostile.cpp LIBS compass_capture LABELS integration TIMEOUT 120)
add_dependencies(test_replay_hostile compass-replay)
compass_gtest(NAME test_replay_golden SOURCES test_replay_golden.cpp LIBS nlohmann_json::nlohmann_json LABELS integration TIMEOUT 120)
add_dependencies(test_replay_golden ${compass_integration_programs})
if(COMPASS_BENCHMARKS)
  add_executable(bench_compassd_e2e bench_compassd_e2e.cpp)
  compass_warnings(bench_compassd_e2e)
  target_link_libraries(bench_compassd_e2e PRIVATE compass_bridge benchmark::benchmark)
  target_compile_definitions(bench_compassd_e2e PRIVATE COMPASS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             COMPASS_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  add_dependencies(bench_compassd_e2e ${compass_integration_programs})
  add_test(NAME bench_compassd_e2e COMMAND ${COMPASS_TEST_ISOLATION} $<TARGET_FILE:bench_compassd_e2e>
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(bench_compassd_e2e PROPERTIES LABELS bench TIMEOUT 600)
endif()
compass_gtest(NAME test_ctl_calibration_file SOURCES test_ctl_calibration_file.cpp LIBS nlohmann_json::nlohmann_json
              LABELS integration TIMEOUT 120)
add_dependencies(test_ctl_calibration_file ${compass_integration_programs})

# NMEA 0183 output read by programs that are not ours: gpsd/gpspipe (Debian) and Signal K's parser
# (npm, installed by the fixture from the committed lock file into the build tree).
find_program(GPSD_EXECUTABLE gpsd PATHS /usr/sbin /sbin)
find_program(GPSPIPE_EXECUTABLE gpspipe)
find_program(NODE_EXECUTABLE node)
find_program(NPM_EXECUTABLE npm)
set(compass_nmea_node_dir ${CMAKE_BINARY_DIR}/tests/nmea)
compass_gtest(NAME test_compassd_nmea SOURCES test_compassd_nmea.cpp LIBS compass_bridge nlohmann_json::nlohmann_json
              LABELS integration TIMEOUT 180)
target_compile_definitions(test_compassd_nmea PRIVATE
  GPSD_EXECUTABLE="${GPSD_EXECUTABLE}" GPSPIPE_EXECUTABLE="${GPSPIPE_EXECUTABLE}" NODE_EXECUTABLE="${NODE_EXECUTABLE}"
  NMEA_NODE_DIR="${compass_nmea_node_dir}" SIGNALK_CHECK_JS="${CMAKE_SOURCE_DIR}/tests/nmea/signalk_check.js")
add_dependencies(test_compassd_nmea compassd compass-sim)
add_test(NAME nmea_npm_ci COMMAND sh -c
         "mkdir -p '${compass_nmea_node_dir}' && cp '${CMAKE_SOURCE_DIR}/tests/nmea/package.json' '${CMAKE_SOURCE_DIR}/tests/nmea/package-lock.json' '${compass_nmea_node_dir}/' && cd '${compass_nmea_node_dir}' && '${NPM_EXECUTABLE}' ci --no-audit --no-fund --loglevel=error")
set_tests_properties(nmea_npm_ci PROPERTIES LABELS integration TIMEOUT 300 FIXTURES_SETUP nmea_node)
set_tests_properties(test_compassd_nmea PROPERTIES FIXTURES_REQUIRED nmea_node
                     ENVIRONMENT "CYCLONEDDS_URI=file://${CMAKE_SOURCE_DIR}/deploy/cyclonedds/loopback.xml")
compass_gtest(NAME test_peer_defences SOURCES test_peer_defences.cpp LIBS compass_bridge LABELS integration TIMEOUT 240)
add_dependencies(test_peer_defences ${compass_integration_programs})
