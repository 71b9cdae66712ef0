# Cross build of the ARM images (configured by ../CMakeLists.txt with toolchain-arm-none-eabi.cmake).
#   compass-f103c8.elf      the STM32F103C8 firmware (72 MHz, I2C1 sensors, USART1 DMA, flash params)
#   compass-qemu.elf        qemu-system-arm -M stm32vldiscovery (24 MHz, sensor models, RAM params)
#   compass-qemu-bench.elf  the estimators' cost per update, printed over USART1 (QEMU, -icount)
cmake_minimum_required(VERSION 3.25)
project(compass_firmware_images C CXX ASM)

if(NOT COMPASS_REPO_DIR OR NOT COMPASS_IMAGE_DIR)
  message(FATAL_ERROR "configure this through firmware/stm32/CMakeLists.txt (COMPASS_REPO_DIR, COMPASS_IMAGE_DIR)")
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${COMPASS_IMAGE_DIR})
set(CMAKE_CXX_FLAGS_MINSIZEREL "-Os")
set(CMAKE_C_FLAGS_MINSIZEREL "-Os")
set(fw ${COMPASS_REPO_DIR}/firmware)
set(stm32 ${fw}/stm32)

# Portable layers, compiled for the Cortex-M3 from the same sources the host builds. Host-only files
# (anything touching files, sockets or threads) are left out by name.
set(COMPASS_HOST_ONLY_REGEX "(file_|posix|_host|/main\\.cpp$|/tests?/)")
function(compass_portable_library name)
  set(files)
  foreach(dir IN LISTS ARGN)
    file(GLOB_RECURSE found CONFIGURE_DEPENDS ${fw}/${dir}/*.cpp)
    list(APPEND files ${found})
  endforeach()
  list(FILTER files EXCLUDE REGEX "${COMPASS_HOST_ONLY_REGEX}")
  if(NOT files)
    add_library(${name} INTERFACE)
    return()
  endif()
  add_library(${name} STATIC ${files})
  target_include_directories(${name} PUBLIC ${fw})
  # Headers the host build generates (the WMM coefficient table), should the device core use them.
  if(COMPASS_HOST_BINARY_DIR AND EXISTS ${COMPASS_HOST_BINARY_DIR}/firmware/core/wmm/generated)
    target_include_directories(${name} PUBLIC ${COMPASS_HOST_BINARY_DIR}/firmware/core/wmm/generated)
  endif()
  # Others' code: warnings are reported, not fatal, except the ones that cost real time on an
  # FPU-less core (double arithmetic).
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wdouble-promotion)
endfunction()
compass_portable_library(compass_fw_protocol protocol)
compass_portable_library(compass_fw_core core)
compass_portable_library(compass_fw_sim sim)

# Own platform code: every warning, an error when the project's CI asks (COMPASS_WERROR).
set(own_flags -Wall -Wextra -Wpedantic -Wdouble-promotion -Wshadow)
if(COMPASS_WERROR)
  list(APPEND own_flags -Werror)
endif()
set(common_sources
  ${stm32}/startup.cpp ${stm32}/stack.cpp ${stm32}/systick_clock.cpp ${stm32}/usart1.cpp
  ${stm32}/iwdg.cpp ${stm32}/core_adapters.cpp)
set(f103_sources
  ${stm32}/clock_f103.cpp ${stm32}/i2c1_f103.cpp ${stm32}/flash_f103.cpp ${stm32}/param_flash_f103.cpp
  ${stm32}/identity.cpp)

# compass_image(NAME LINKER_SCRIPT [BUDGET_FLASH bytes] [BUDGET_RAM bytes] SOURCES ... LIBS ... DEFINES ...)
function(compass_image)
  cmake_parse_arguments(I "" "NAME;LINKER_SCRIPT;BUDGET_FLASH;BUDGET_RAM" "SOURCES;LIBS;DEFINES" ${ARGN})
  add_executable(${I_NAME} ${common_sources} ${I_SOURCES})
  set_target_properties(${I_NAME} PROPERTIES SUFFIX ".elf")
  target_include_directories(${I_NAME} PRIVATE ${fw})
  target_compile_options(${I_NAME} PRIVATE ${own_flags})
  target_compile_definitions(${I_NAME} PRIVATE ${I_DEFINES})
  target_link_libraries(${I_NAME} PRIVATE ${I_LIBS} m)
  target_link_options(${I_NAME} PRIVATE
    -L${stm32}/linker -T${I_LINKER_SCRIPT} -Wl,-Map=${COMPASS_IMAGE_DIR}/${I_NAME}.map
    -Wl,--print-memory-usage)
  set_target_properties(${I_NAME} PROPERTIES LINK_DEPENDS
    "${stm32}/linker/${I_LINKER_SCRIPT};${stm32}/linker/sections.ld")
  # After the link: fail if anything pulled in the heap, then print the size report.
  add_custom_command(TARGET ${I_NAME} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DELF=$<TARGET_FILE:${I_NAME}> -DNM=${CMAKE_NM} -DSIZE=${CMAKE_SIZE}
            -DBUDGET_FLASH=${I_BUDGET_FLASH} -DBUDGET_RAM=${I_BUDGET_RAM}
            -P ${stm32}/cross/check_image.cmake
    VERBATIM)
endfunction()

compass_image(NAME compass-f103c8 LINKER_SCRIPT f103c8.ld BUDGET_FLASH 49152 BUDGET_RAM 12288
  SOURCES ${stm32}/main_f103.cpp ${f103_sources}
  LIBS compass_fw_core compass_fw_protocol)
# QEMU: TX is polled (no ring needed), and RX is held back by QEMU while RXNE is set.
compass_image(NAME compass-qemu LINKER_SCRIPT qemu_vldiscovery.ld BUDGET_RAM 8192
  SOURCES ${stm32}/main_qemu.cpp
  LIBS compass_fw_sim compass_fw_core compass_fw_protocol
  DEFINES COMPASS_USART_TX_RING=16 COMPASS_USART_RX_RING=64)
compass_image(NAME compass-qemu-bench LINKER_SCRIPT qemu_vldiscovery.ld
  SOURCES ${stm32}/main_qemu_bench.cpp
  LIBS compass_fw_core compass_fw_protocol
  DEFINES COMPASS_USART_TX_RING=16 COMPASS_USART_RX_RING=64)
