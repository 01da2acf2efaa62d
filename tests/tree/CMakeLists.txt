# The tree is self-contained: nothing refers to a path outside the checkout.
add_test(NAME tree.self_contained COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_self_contained.sh)
set_tests_properties(tree.self_contained PROPERTIES TIMEOUT 60 LABELS unit
  ENVIRONMENT "CFSIM_SRC=${CMAKE_SOURCE_DIR}")

# Model code cannot include DDS: probes built as model libraries (not part of `all`); the two
# that include DDS must fail with the guard's message, the plain one must build.
foreach(probe model_includes_dds model_includes_types model_plain)
  cfsim_model_library(cfsim_probe_${probe} ${probe}.c)
  target_link_libraries(cfsim_probe_${probe} PRIVATE cfsim_param)
  target_include_directories(cfsim_probe_${probe} PRIVATE ${CMAKE_SOURCE_DIR}/services/runtime
                                                          ${CMAKE_BINARY_DIR})
  set_target_properties(cfsim_probe_${probe} PROPERTIES EXCLUDE_FROM_ALL ON)
endforeach()
add_test(NAME tree.model_without_dds
  COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target cfsim_probe_model_includes_dds)
add_test(NAME tree.model_without_idl_types
  COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target cfsim_probe_model_includes_types)
set_tests_properties(tree.model_without_dds tree.model_without_idl_types PROPERTIES
  PASS_REGULAR_EXPRESSION "model code must not include DDS" TIMEOUT 120)
add_test(NAME tree.model_plain_headers
  COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target cfsim_probe_model_plain)
set_tests_properties(tree.model_plain_headers PROPERTIES TIMEOUT 120)

# A service's program links its own service only (its adapter library), not all of them.
get_property(service_roles GLOBAL PROPERTY CFSIM_SERVICE_ROLES)
list(JOIN service_roles "," service_roles) # a ';' would split the ENVIRONMENT list
add_test(NAME tree.service_links_own COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_service_links_own.sh)
set_tests_properties(tree.service_links_own PROPERTIES TIMEOUT 60 LABELS unit
  ENVIRONMENT "CFSIM_BIN=${CFSIM_BIN_DIR};CFSIM_SERVICE_ROLES=${service_roles}")
