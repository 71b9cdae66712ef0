compass_gtest(NAME test_broad_metric SOURCES test_metric.cpp LIBS compass_eval_lib compass_math)
compass_gtest(NAME test_eval_cli SOURCES test_eval_cli.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_eval_cli compass-eval)
compass_gtest(NAME test_broad_trial SOURCES test_broad_trial.cpp LIBS compass_eval_lib compass_ahrs compass_thesis
              LABELS accuracy TIMEOUT 120)
if(COMPASS_BENCHMARKS)
  add_executable(bench_estimator bench_estimator.cpp)
  compass_warnings(bench_estimator)
  target_link_libraries(bench_estimator PRIVATE compass_eval_lib compass_ahrs compass_thesis benchmark::benchmark)
  target_compile_definitions(bench_estimator PRIVATE COMPASS_SHARED_DIR="${COMPASS_SHARED_DIR}")
  add_test(NAME bench_estimator COMMAND bench_estimator --benchmark_min_time=0.05
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(bench_estimator PROPERTIES LABELS bench TIMEOUT 120)
endif()
# compass-eval scenarios: the simulator's scenarios through the host fusion and the thesis (runs the executable).
compass_gtest(NAME test_eval_scenarios SOURCES test_eval_scenarios.cpp LIBS nlohmann_json::nlohmann_json
              LABELS accuracy TIMEOUT 300)
add_dependencies(test_eval_scenarios compass-eval)
compass_gtest(NAME test_scenario_accuracy SOURCES test_scenario_accuracy.cpp LIBS nlohmann_json::nlohmann_json
              LABELS accuracy TIMEOUT 120)
add_dependencies(test_scenario_accuracy compass-eval)
