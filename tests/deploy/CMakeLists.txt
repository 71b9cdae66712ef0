# Deploy tests: a staged `cmake --install`, systemd-analyze verify/security on the unit, sysusers,
# udev rule and the example configuration (validated by compassd's own parser when it is built).
compass_gtest(NAME test_deploy SOURCES test_deploy.cpp LIBS PkgConfig::TOMLPP LABELS integration)
target_compile_definitions(test_deploy PRIVATE COMPASS_BUILD_DIR="${CMAKE_BINARY_DIR}")
if(TARGET compass_service_base)
  target_link_libraries(test_deploy PRIVATE compass_service_base)
  target_compile_definitions(test_deploy PRIVATE COMPASS_HAVE_SERVICE_CONFIG=1)
endif()
# The staged install needs every installed program built first.
get_property(installed_programs GLOBAL PROPERTY COMPASS_INSTALLED_PROGRAMS)
if(installed_programs)
  add_dependencies(test_deploy ${installed_programs})
endif()

# The LAN profile inside a network namespace of its own (label lan: not part of the sanitizer run).
add_executable(test_lan_profile test_lan_profile.cpp)
compass_warnings(test_lan_profile)
target_link_libraries(test_lan_profile PRIVATE compass_bridge compass_gtest_main)
target_compile_definitions(test_lan_profile PRIVATE COMPASS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  COMPASS_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(test_lan_profile compass-echo)
add_test(NAME test_lan_profile COMMAND test_lan_profile WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(test_lan_profile PROPERTIES LABELS lan TIMEOUT 120)
compass_test_properties(test_lan_profile)
