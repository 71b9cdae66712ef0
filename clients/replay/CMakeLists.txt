# compass-replay: feeds a capture back through a pty (into the real compassd) or to stdout.
add_executable(compass-replay main.cpp)
target_link_libraries(compass-replay PRIVATE compass_capture CLI11::CLI11 compass_version nlohmann_json::nlohmann_json util)
compass_warnings(compass-replay)
