# compass-top: the fleet as a live terminal table (and plain/JSON snapshots for scripts).
add_executable(compass-top main.cpp columns.cpp dds_feed.cpp fleet_model.cpp snapshot_output.cpp table_view.cpp
  terminal.cpp)
target_link_libraries(compass-top PRIVATE compass_bridge CLI11::CLI11)
target_compile_definitions(compass-top PRIVATE COMPASS_VERSION="${PROJECT_VERSION}")
compass_warnings(compass-top)
