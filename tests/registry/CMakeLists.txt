# The service registry (services/runtime/cfs_service_registry.h): what it derives holds
# (test_registry), and a toy block built from a registry line alone runs in lockstep with the
# built-in services, distributed and fused, with byte-identical logs (test_toy_block.sh).
add_executable(test_registry test_registry.c)
# every call to cfs_scenario_apply goes through the test's wrapper: it records which tables a
# service's create reads
target_link_libraries(test_registry PRIVATE cfsim_services cfsim_runtime cfsim_registry
  PkgConfig::CMOCKA -Wl,--wrap=cfs_scenario_apply)
add_test(NAME registry.test_registry COMMAND test_registry)
set_tests_properties(registry.test_registry PROPERTIES TIMEOUT 60 LABELS unit)

# The toy block: its folder would hold these three files; this line is its CMake line.
add_library(cfsim_toy_service STATIC toy_service.c)
target_link_libraries(cfsim_toy_service PUBLIC cfsim_services cfsim_runtime)
add_executable(cfsim-toy toy_main.c)
target_link_libraries(cfsim-toy PRIVATE cfsim_toy_service)
add_executable(toy-fused toy_fused.c)
target_link_libraries(toy-fused PRIVATE cfsim_toy_service)
add_test(NAME registry_toy_block COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_toy_block.sh)
set_tests_properties(registry_toy_block PROPERTIES TIMEOUT 180 LABELS integration
  ENVIRONMENT "CFSIM_BIN=${CFSIM_BIN_DIR};CFSIM_SRC=${CMAKE_SOURCE_DIR}")
