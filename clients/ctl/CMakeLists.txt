# compass-ctl: commands to a device through compassd's command topics, printing the device's reply.
add_executable(compass-ctl main.cpp)
target_link_libraries(compass-ctl PRIVATE compass_bridge CLI11::CLI11 compass_version)
compass_warnings(compass-ctl)
