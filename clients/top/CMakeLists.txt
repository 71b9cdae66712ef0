# compass-top: the fleet as a live terminal table (and plain/JSON snapshots for scripts).
# The model, the columns and the drawing are a library so tests can draw frames without a terminal.
add_library(compass_top STATIC columns.cpp dds_feed.cpp fleet_model.cpp snapshot_output.cpp table_view.cpp
  terminal.cpp)
target_include_directories(compass_top PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(compass_top PUBLIC compass_bridge compass_fleet_readers)
compass_warnings(compass_top)

add_executable(compass-top main.cpp)
target_link_libraries(compass-top PRIVATE compass_top CLI11::CLI11 compass_version)
compass_warnings(compass-top)

include(GNUInstallDirs)
install(FILES compass-top.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
