# Integration tests: real processes on loopback DDS (inside a private network namespace where
# allowed), launched by the launcher or by hand.
add_executable(cfsim-testchain testchain.c)
target_link_libraries(cfsim-testchain PRIVATE cfsim_runtime cfsim_registry)
add_executable(chain_ref chain_ref.c)

function(cfsim_integration_test name script timeout)
  add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${timeout} LABELS integration
    ENVIRONMENT "CFSIM_BIN=${CFSIM_BIN_DIR};CFSIM_SRC=${CMAKE_SOURCE_DIR}")
endfunction()

cfsim_integration_test(runtime_chain_reference test_chain.sh 120)
