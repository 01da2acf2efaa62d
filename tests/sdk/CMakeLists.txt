# Issue 11: the SDK installed and used out of tree, cfsim-check, registration checks.
add_executable(cfsim-sdk-probe probe.c)
target_link_libraries(cfsim-sdk-probe PRIVATE cfsim_runtime cfsim_registry)

add_executable(test_replace_lineup test_replace_lineup.c)
target_link_libraries(test_replace_lineup PRIVATE cfsim_core PkgConfig::CMOCKA)
add_test(NAME sdk.test_replace_lineup COMMAND test_replace_lineup)
set_tests_properties(sdk.test_replace_lineup PROPERTIES TIMEOUT 60 LABELS unit)

if(COMMAND cfsim_integration_test)
  # install into a temporary prefix, build clients/example-controller against it, fly it
  cfsim_integration_test(sdk_install_example test_sdk_install.sh 600)
  cfsim_integration_test(sdk_check_golden test_check.sh 180)
  cfsim_integration_test(sdk_registration_checks test_registration.sh 90)
  # issue 21: libcfsim-client and the cfsim Python package from an install
  cfsim_integration_test(python_install test_python_install.sh 240)
endif()
