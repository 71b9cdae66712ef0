# compass-echo: print the compass topics, like `ros2 topic echo`.
add_executable(compass-echo main.cpp echo.cpp)
target_link_libraries(compass-echo PRIVATE compass_bridge CLI11::CLI11 compass_version)
compass_warnings(compass-echo)
