# The C++ example as a program outside this tree would build it: only find_package(compass).
cmake_minimum_required(VERSION 3.16)
project(attitude_echo_cpp LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(compass 0.1 CONFIG REQUIRED)
add_executable(attitude_echo attitude_echo.cpp)
target_link_libraries(attitude_echo PRIVATE compass::idl)
