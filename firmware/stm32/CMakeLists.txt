# The ARM images (compass-f103c8.elf, compass-qemu.elf and the estimator benchmark image) are a
# separate CMake build with the arm-none-eabi toolchain (cross/), driven from the host build as an
# external project. Images land in <build>/firmware/; the sub-build prints their size report.
if(NOT COMPASS_FIRMWARE)
  return()
endif()
find_program(COMPASS_ARM_GCC arm-none-eabi-gcc)
if(NOT COMPASS_ARM_GCC)
  message(STATUS "arm-none-eabi-gcc not found: the STM32 and QEMU images are not built")
  return()
endif()

include(ExternalProject)
set(COMPASS_FIRMWARE_DIR ${CMAKE_BINARY_DIR}/firmware CACHE INTERNAL "where the ARM images land")
ExternalProject_Add(compass_firmware
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/cross
  BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR}/cross
  CMAKE_ARGS
    -DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_SOURCE_DIR}/toolchain-arm-none-eabi.cmake
    -DCMAKE_BUILD_TYPE=MinSizeRel
    -DCOMPASS_REPO_DIR=${CMAKE_SOURCE_DIR}
    -DCOMPASS_IMAGE_DIR=${COMPASS_FIRMWARE_DIR}
    -DCOMPASS_HOST_BINARY_DIR=${CMAKE_BINARY_DIR}
    -DCOMPASS_WERROR=${COMPASS_WERROR}
  # The machine is shared: the sub-build never runs more than two compilers.
  BUILD_COMMAND ${CMAKE_COMMAND} --build <BINARY_DIR> -j 2
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  BUILD_BYPRODUCTS
    ${COMPASS_FIRMWARE_DIR}/compass-f103c8.elf
    ${COMPASS_FIRMWARE_DIR}/compass-qemu.elf
    ${COMPASS_FIRMWARE_DIR}/compass-qemu-bench.elf
  USES_TERMINAL_BUILD ON)
