compass_gtest(NAME test_sim_motion SOURCES test_motion.cpp LIBS compass_sim_models)
compass_gtest(NAME test_compass_sim SOURCES test_compass_sim.cpp LIBS compass_protocol nlohmann_json::nlohmann_json LABELS unit)
add_dependencies(test_compass_sim compass-sim compass-decode)
compass_gtest(NAME test_thermal_profile SOURCES test_thermal_profile.cpp LIBS compass_sim_models LABELS unit)
