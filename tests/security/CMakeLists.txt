# DDS Security (--secure): the probe the integration tests (tests/integration/test_secure*.sh)
# use as an outsider or an under-privileged participant (capture_lo.py records the loopback
# packets for them), and the check that the permissions table qos/secure/policy.txt matches the
# services' task declarations.
add_executable(cfsim-secprobe secprobe.c)
target_link_libraries(cfsim-secprobe PRIVATE cfsim_runtime)

add_executable(test_policy test_policy.c)
target_link_libraries(test_policy PRIVATE cfsim_services cfsim_runtime cfsim_registry
                      PkgConfig::CMOCKA)
add_test(NAME security.test_policy COMMAND test_policy)
set_tests_properties(security.test_policy PROPERTIES TIMEOUT 60 LABELS unit)
