# compass_gtest(NAME name SOURCES ... LIBS ... [LABELS unit|integration|accuracy|lan|qemu ...])
# One GoogleTest executable in build/bin, registered with CTest under its labels.
# The test's working directory is the source tree's root, so ../shared/data is reachable.
# Every test runs in a network namespace of its own (tests/common/isolated_netns.sh) and reports
# skips as skipped (exit 77, tests/common/skip_exit.hpp).
set(COMPASS_TEST_ISOLATION ${CMAKE_SOURCE_DIR}/tests/common/isolated_netns.sh)

# CTest properties every test shares, also for tests added with add_test by hand: skips shown as
# skipped, and the qemu and lan tiers marked required (under CI=true their skip is a failure).
function(compass_test_properties name)
  set_property(TEST ${name} PROPERTY SKIP_RETURN_CODE 77)
  get_property(labels TEST ${name} PROPERTY LABELS)
  foreach(tier qemu lan)
    if(tier IN_LIST labels)
      set_property(TEST ${name} APPEND PROPERTY ENVIRONMENT COMPASS_REQUIRED_TIER=${tier})
    endif()
  endforeach()
endfunction()

function(compass_gtest)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  compass_warnings(${T_NAME})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest compass_gtest_main)
  target_compile_definitions(${T_NAME} PRIVATE
    COMPASS_SOURCE_DIR="${CMAKE_SOURCE_DIR}" COMPASS_SHARED_DIR="${COMPASS_SHARED_DIR}"
    COMPASS_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  add_test(NAME ${T_NAME} COMMAND ${COMPASS_TEST_ISOLATION} $<TARGET_FILE:${T_NAME}> WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
  compass_test_properties(${T_NAME})
endfunction()
