# Issue 11: the SDK installed and used out of tree, cfsim-check, registration checks.
add_executable(cfsim-sdk-probe probe.c)
target_link_libraries(cfsim-sdk-probe PRIVATE cfsim_runtime cfsim_registry)

if(COMMAND cfsim_integration_test)
  # install into a temporary prefix, build clients/example-controller against it, fly it
  cfsim_integration_test(sdk_install_example test_sdk_install.sh 600)
  cfsim_integration_test(sdk_check_golden test_check.sh 180)
  cfsim_integration_test(sdk_registration_checks test_registration.sh 90)
endif()
