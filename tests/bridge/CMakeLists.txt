# Bridge tests: all DDS on loopback (each test sets CYCLONEDDS_URI to deploy/cyclonedds/loopback.xml).
add_library(compass_bridge_test_support INTERFACE)
target_include_directories(compass_bridge_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

compass_gtest(NAME test_bridge_dds SOURCES test_dds_roundtrip.cpp LIBS compass_bridge compass_bridge_test_support)
compass_gtest(NAME test_bridge_ros2 SOURCES test_ros2_twins.cpp LIBS compass_bridge compass_bridge_test_support)
compass_gtest(NAME test_bridge_mapping SOURCES test_mapping.cpp LIBS compass_bridge)
compass_gtest(NAME test_bridge_echo SOURCES test_echo.cpp LIBS compass_bridge compass_bridge_test_support
  LABELS integration)
add_dependencies(test_bridge_echo compass-echo)
compass_gtest(NAME test_bridge_fields SOURCES test_fields_and_listener.cpp LIBS compass_bridge compass_bridge_test_support)
compass_gtest(NAME test_bridge_shared_writers SOURCES test_shared_writers.cpp LIBS compass_bridge compass_bridge_test_support)
compass_gtest(NAME test_bridge_stuck_reader SOURCES test_stuck_reader.cpp LIBS compass_bridge compass_bridge_test_support
  LABELS integration)
add_dependencies(test_bridge_stuck_reader compass-echo)
# Own main (the binary re-runs itself as the dying publisher).
add_executable(test_bridge_liveliness test_liveliness.cpp)
compass_warnings(test_bridge_liveliness)
target_link_libraries(test_bridge_liveliness PRIVATE compass_bridge compass_bridge_test_support compass_gtest_main)
target_compile_definitions(test_bridge_liveliness PRIVATE COMPASS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME test_bridge_liveliness COMMAND ${COMPASS_TEST_ISOLATION} $<TARGET_FILE:test_bridge_liveliness>
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(test_bridge_liveliness PROPERTIES LABELS integration TIMEOUT 120)
compass_test_properties(test_bridge_liveliness)

if(COMPASS_BENCHMARKS)
  add_executable(bench_bridge bench_bridge.cpp)
  compass_warnings(bench_bridge)
  target_link_libraries(bench_bridge PRIVATE compass_bridge benchmark::benchmark)
  target_compile_definitions(bench_bridge PRIVATE COMPASS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_test(NAME bench_bridge COMMAND ${COMPASS_TEST_ISOLATION} $<TARGET_FILE:bench_bridge> --benchmark_min_time=0.01
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(bench_bridge PROPERTIES LABELS bench)
endif()

# A peer built from the first appendable member list of device_status, never from compass.idl.
idlc_generate(TARGET compass_idl_status_v1 FILES ${CMAKE_CURRENT_SOURCE_DIR}/compat/device_status_v1.idl
  WARNINGS no-implicit-extensibility)
add_executable(status_v1_peer compat/status_v1_peer.cpp)
compass_warnings(status_v1_peer)
target_link_libraries(status_v1_peer PRIVATE compass_idl_status_v1 CycloneDDS::ddsc)
set_target_properties(status_v1_peer PROPERTIES LINKER_LANGUAGE CXX)
compass_gtest(NAME test_bridge_types_compat SOURCES test_types_compat.cpp LIBS compass_bridge compass_bridge_test_support
  LABELS integration)
add_dependencies(test_bridge_types_compat status_v1_peer)
