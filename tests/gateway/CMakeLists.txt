# cmocka unit tests of the gateway's wire codec, socket helpers and shared participant code.
add_executable(test_gw_wire test_gw_wire.c)
target_link_libraries(test_gw_wire PRIVATE cfsim_gateway_wire PkgConfig::CMOCKA)
add_test(NAME gateway.test_gw_wire COMMAND test_gw_wire)

add_executable(test_gw_task test_gw_task.c)
target_link_libraries(test_gw_task PRIVATE cfsim_gateway_task PkgConfig::CMOCKA)
add_test(NAME gateway.test_gw_task COMMAND test_gw_task)

set_tests_properties(gateway.test_gw_wire gateway.test_gw_task PROPERTIES TIMEOUT 60 LABELS unit)
