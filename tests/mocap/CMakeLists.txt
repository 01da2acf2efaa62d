# cmocka unit tests of the motion-capture sensor (services/mocap/mocap.c).
add_executable(test_mocap test_mocap.c)
target_link_libraries(test_mocap PRIVATE cfsim_mocap_model PkgConfig::CMOCKA m)
add_test(NAME mocap.test_mocap COMMAND test_mocap)
set_tests_properties(mocap.test_mocap PROPERTIES TIMEOUT 60 LABELS unit)
