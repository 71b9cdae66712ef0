# compass-replay: feeds a capture back through a pty (into the real compassd) or to stdout.
add_executable(compass-replay main.cpp)
target_link_libraries(compass-replay PRIVATE compass_service_base CLI11::CLI11 compass_version util)
compass_warnings(compass-replay)
