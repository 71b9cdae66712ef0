# compass-decode: a recorded or live byte stream in, one JSON line per accepted message out.
add_library(compass_message_json STATIC message_json.cpp)
target_include_directories(compass_message_json PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(compass_message_json PUBLIC compass_protocol nlohmann_json::nlohmann_json)
compass_warnings(compass_message_json)

add_executable(compass-decode main.cpp)
target_link_libraries(compass-decode PRIVATE compass_message_json compass_version)
compass_warnings(compass-decode)
