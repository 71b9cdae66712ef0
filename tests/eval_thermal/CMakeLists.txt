# compass-eval thermal: the simulated unit's chamber calibration (h-thermal). Runs the real executable.
compass_gtest(NAME test_eval_thermal SOURCES test_eval_thermal.cpp LIBS nlohmann_json::nlohmann_json
              LABELS integration)
add_dependencies(test_eval_thermal compass-eval)
# The tempsweep turntable test with and without the temperature calibration (a few runs of ~2 s).
compass_gtest(NAME test_eval_tempsweep SOURCES test_eval_tempsweep.cpp LIBS nlohmann_json::nlohmann_json
              LABELS accuracy)
add_dependencies(test_eval_tempsweep compass-eval)
