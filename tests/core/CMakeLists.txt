compass_gtest(NAME test_core_conventions SOURCES test_conventions.cpp LIBS compass_math compass_thesis)
compass_gtest(NAME test_core_altitude SOURCES test_altitude.cpp LIBS compass_baro)
compass_gtest(NAME test_core_ahrs SOURCES test_ahrs.cpp LIBS compass_ahrs)
compass_gtest(NAME test_core_ahrs_rest SOURCES test_ahrs_rest.cpp LIBS compass_ahrs)
compass_gtest(NAME test_core_elementary SOURCES test_elementary.cpp LIBS compass_math)
compass_gtest(NAME test_core_thesis SOURCES test_thesis.cpp LIBS compass_thesis)
# The portable core must compile for the MCU (Cortex-M3, float, no exceptions/RTTI).
find_program(COMPASS_ARM_GXX arm-none-eabi-g++)
if(COMPASS_ARM_GXX)
  add_test(NAME core_compiles_for_arm
           COMMAND ${COMPASS_ARM_GXX} -std=c++17 -mcpu=cortex-m3 -mthumb -Os -fno-exceptions -fno-rtti
                   -Wall -Wextra -Wpedantic $<$<BOOL:${COMPASS_WERROR}>:-Werror> -I${CMAKE_SOURCE_DIR}/firmware
                   -I${CMAKE_BINARY_DIR}/firmware/core/wmm/generated
                   -c ${CMAKE_CURRENT_SOURCE_DIR}/arm_compile_check.cpp -o ${CMAKE_CURRENT_BINARY_DIR}/arm_compile_check.o)
  set_tests_properties(core_compiles_for_arm PROPERTIES LABELS unit TIMEOUT 120)
endif()
