# cmocka unit tests of the launcher's parts (clients/launcher): the hosts file and the ssh
# command quoting.
add_executable(test_hosts test_hosts.c)
target_link_libraries(test_hosts PRIVATE cfsim_launch_parts PkgConfig::CMOCKA)
add_test(NAME launcher.test_hosts COMMAND test_hosts)
set_tests_properties(launcher.test_hosts PROPERTIES TIMEOUT 60 LABELS unit)
