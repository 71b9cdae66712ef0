# LAN tests: hosts as network namespaces joined by veth pairs that each test makes and removes.
add_test(NAME test_secure_lan COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_secure_lan.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR})
set_tests_properties(test_secure_lan PROPERTIES LABELS lan TIMEOUT 240 SKIP_RETURN_CODE 77)
