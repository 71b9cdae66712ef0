# compassd: one CMake build for everything host-side; the ARM firmware images are a separate
# toolchain build driven from here (firmware/stm32) when arm-none-eabi-gcc is installed.
cmake_minimum_required(VERSION 3.25)
project(compassd VERSION 0.1.0 LANGUAGES C CXX)  # C: idlc emits C

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(COMPASS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(COMPASS_FUZZ "Build only the libFuzzer targets (needs clang)" OFF)
option(COMPASS_BENCHMARKS "Build the Google Benchmark programs" ON)
option(COMPASS_FIRMWARE "Build the ARM firmware images when arm-none-eabi-gcc is found" ON)
set(COMPASS_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH
    "The shared/ folder with BROAD and WMM data (tests read ../shared/data)")

# Installed like a Debian package by default (the .debs are built from this install): prefix /usr,
# so GNUInstallDirs gives the multiarch libdir (lib/x86_64-linux-gnu) that Debian's tools search.
if(CMAKE_INSTALL_PREFIX_INITIALIZED_TO_DEFAULT)
  set(CMAKE_INSTALL_PREFIX /usr CACHE PATH "Install prefix" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(CompassWarnings)
include(CompassSanitizers)
include(CompassSubdirs)
include(CompassTesting)

# compass/version.hpp: the one version number every program prints with --version.
configure_file(cmake/version.hpp.in ${CMAKE_BINARY_DIR}/generated/compass/version.hpp @ONLY)
add_library(compass_version INTERFACE)
target_include_directories(compass_version INTERFACE ${CMAKE_BINARY_DIR}/generated)

enable_testing()

if(COMPASS_FUZZ)
  # Fuzz build: the portable layers and the fuzz targets only, all instrumented for coverage so
  # libFuzzer is guided by the parsers' branches, not just the harness's.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -g)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(firmware/protocol)
  add_subdirectory(firmware/core)
  add_subdirectory(tests/fuzz)
  return()
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CLI11 QUIET)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
if(COMPASS_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# An install() without a COMPONENT is a client's: it lands in the compass-tools package.
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME tools)

add_subdirectory(firmware)
add_subdirectory(idl)
add_subdirectory(bridge)
add_subdirectory(service)
add_subdirectory(clients)
add_subdirectory(deploy)
add_subdirectory(tests)

include(CompassPackaging)
