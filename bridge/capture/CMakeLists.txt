# compass_capture: the capture file format (CAPTURE.md), on its own so that compassd (which writes
# captures) and compass-replay (which reads them) share it without anything else of either.
add_library(compass_capture STATIC capture.cpp)
target_include_directories(compass_capture PUBLIC ${PROJECT_SOURCE_DIR})
compass_warnings(compass_capture)
