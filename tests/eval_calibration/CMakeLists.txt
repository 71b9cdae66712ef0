# compass-eval calibration|turntable on the simulated unit (h-calib). Runs the real executable.
compass_gtest(NAME test_eval_calibration SOURCES test_eval_calibration.cpp LIBS nlohmann_json::nlohmann_json
              LABELS integration)
add_dependencies(test_eval_calibration compass-eval)
# The issue's accuracy targets on the simulated units (about 30 s of compass-eval runs).
compass_gtest(NAME test_eval_targets SOURCES test_eval_targets.cpp LIBS nlohmann_json::nlohmann_json
              LABELS accuracy)
add_dependencies(test_eval_targets compass-eval)
