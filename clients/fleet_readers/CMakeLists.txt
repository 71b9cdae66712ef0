# compass_fleet_readers: the readers every fleet view subscribes with (compass-top, compass-web
# and their tests), so the topics, their QoS and the order they are taken in are written once.
add_library(compass_fleet_readers STATIC fleet_readers.cpp)
target_include_directories(compass_fleet_readers PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(compass_fleet_readers PUBLIC compass_bridge)
compass_warnings(compass_fleet_readers)
