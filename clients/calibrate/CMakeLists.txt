# compass-calibrate: the calibration workflow through compassd (host fit, quality, plot, apply).
add_executable(compass-calibrate main.cpp collector.cpp sources.cpp svg_plot.cpp)
target_link_libraries(compass-calibrate PRIVATE compass_fusion compass_bridge nlohmann_json::nlohmann_json CLI11::CLI11 compass_version)
compass_warnings(compass-calibrate)
