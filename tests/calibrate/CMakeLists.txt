# compass-calibrate on recorded samples (h-calib). Runs the real executable.
compass_gtest(NAME test_compass_calibrate SOURCES test_compass_calibrate.cpp
              LIBS compass_fusion nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(test_compass_calibrate compass-calibrate)
compass_gtest(NAME test_calibrate_e2e SOURCES test_calibrate_e2e.cpp LIBS nlohmann_json::nlohmann_json
              LABELS integration TIMEOUT 120)
add_dependencies(test_calibrate_e2e compass-calibrate compassd compass-sim)
compass_gtest(NAME test_calibrate_precheck SOURCES test_calibrate_precheck.cpp LABELS integration TIMEOUT 120)
add_dependencies(test_calibrate_precheck compass-calibrate compassd compass-sim)
