# compass-ctl: commands to a device through compassd's command topics, printing the device's reply.
add_executable(compass-ctl main.cpp calibration_file.cpp)
target_link_libraries(compass-ctl PRIVATE compass_bridge CLI11::CLI11 compass_version nlohmann_json::nlohmann_json)
target_include_directories(compass-ctl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
compass_warnings(compass-ctl)
