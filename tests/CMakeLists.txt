# Test modules mirror the source layout; fuzz targets build only in a COMPASS_FUZZ build.
# compass_gtest_main: GoogleTest's main with skips reported to CTest (common/skip_exit.hpp).
add_library(compass_gtest_main STATIC common/gtest_main.cpp)
target_link_libraries(compass_gtest_main PUBLIC GTest::gtest)
target_include_directories(compass_gtest_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
compass_add_child_dirs(EXCEPT fuzz)
