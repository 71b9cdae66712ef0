# compass-web: the fleet in a browser (HTTP, one WebSocket, Prometheus /metrics), a DDS subscriber
# like compass-echo. The page's files are embedded into the executable at build time, so the
# program needs no installed asset folder and the browser fetches nothing from elsewhere.
find_package(Boost 1.74 REQUIRED)  # header-only: Asio and Beast

set(web_assets index.html device.html app.css common.js fleet.js device.js favicon.svg)
set(web_asset_paths)
foreach(asset IN LISTS web_assets)
  list(APPEND web_asset_paths ${CMAKE_CURRENT_SOURCE_DIR}/assets/${asset})
endforeach()
string(REPLACE ";" "|" web_asset_arg "${web_asset_paths}")  # a list would split the command
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
          -DASSETS=${web_asset_arg} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${web_asset_paths} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the compass-web page" VERBATIM)

add_library(compass_web STATIC fleet.cpp metrics.cpp wire.cpp commands.cpp server.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
target_include_directories(compass_web PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(compass_web PUBLIC compass_bridge compass_fleet_readers spdlog::spdlog nlohmann_json::nlohmann_json Boost::headers
                      compass_version)
compass_warnings(compass_web)

add_executable(compass-web main.cpp)
target_link_libraries(compass-web PRIVATE compass_web CLI11::CLI11)
compass_warnings(compass-web)
