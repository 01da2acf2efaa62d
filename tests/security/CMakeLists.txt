# DDS Security (--secure): the probe the integration tests (tests/integration/test_secure*.sh)
# use as an outsider or an under-privileged participant, and the check that the permissions
# table qos/secure/policy.txt matches the services' task declarations.
add_executable(cfsim-secprobe secprobe.c)
target_link_libraries(cfsim-secprobe PRIVATE cfsim_runtime)
