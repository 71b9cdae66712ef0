# The ARM images: their memory map and budget (label unit), and under qemu-system-arm (label qemu): the protocol stream and commands of
# compass-qemu.elf, and the estimator cost figures of compass-qemu-bench.elf. Each test skips
# cleanly when qemu-system-arm or the image is absent.
if(NOT DEFINED COMPASS_FIRMWARE_DIR)
  set(COMPASS_FIRMWARE_DIR ${CMAKE_BINARY_DIR}/firmware)
endif()
add_library(compass_qemu_runner STATIC qemu_runner.cpp elf_image.cpp)
target_link_libraries(compass_qemu_runner PUBLIC compass_protocol)
target_include_directories(compass_qemu_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
compass_warnings(compass_qemu_runner)

compass_gtest(NAME test_qemu_image SOURCES test_qemu_image.cpp LIBS compass_qemu_runner
  LABELS qemu TIMEOUT 90)
target_compile_definitions(test_qemu_image PRIVATE COMPASS_FIRMWARE_DIR="${COMPASS_FIRMWARE_DIR}")
if(TARGET compass_firmware)
  add_dependencies(test_qemu_image compass_firmware)
endif()

compass_gtest(NAME test_qemu_bench SOURCES test_qemu_bench.cpp LIBS compass_qemu_runner
  LABELS qemu TIMEOUT 90)
target_compile_definitions(test_qemu_bench PRIVATE COMPASS_FIRMWARE_DIR="${COMPASS_FIRMWARE_DIR}")
if(TARGET compass_firmware)
  add_dependencies(test_qemu_bench compass_firmware)
endif()

# The images' memory map and budget, read from the ELF files (label unit: no QEMU needed).
compass_gtest(NAME test_image_budget SOURCES test_image_budget.cpp LIBS compass_qemu_runner LABELS unit)
target_compile_definitions(test_image_budget PRIVATE COMPASS_FIRMWARE_DIR="${COMPASS_FIRMWARE_DIR}")
if(TARGET compass_firmware)
  add_dependencies(test_image_budget compass_firmware)
  target_compile_definitions(test_image_budget PRIVATE COMPASS_FIRMWARE_BUILT=1)
else()
  target_compile_definitions(test_image_budget PRIVATE COMPASS_FIRMWARE_BUILT=0)
endif()

# The register-free arithmetic of firmware/stm32 (baud divisor, I2C timing, watchdog, stall clock).
compass_gtest(NAME test_stm32_timing SOURCES test_stm32_timing.cpp LIBS compass_protocol LABELS unit)
compass_gtest(NAME test_byte_ring SOURCES test_byte_ring.cpp LIBS compass_protocol LABELS unit)

# compass-qemu.elf feeding compassd through QEMU's -serial pty, the attitude read on DDS (label qemu).
compass_gtest(NAME test_qemu_compassd SOURCES test_qemu_compassd.cpp LIBS compass_qemu_runner compass_bridge
  LABELS qemu TIMEOUT 120)
target_compile_definitions(test_qemu_compassd PRIVATE COMPASS_FIRMWARE_DIR="${COMPASS_FIRMWARE_DIR}")
add_dependencies(test_qemu_compassd compassd)
if(TARGET compass_firmware)
  add_dependencies(test_qemu_compassd compass_firmware)
endif()
