# Integration tests: real processes on loopback DDS, launched by the launcher.
add_executable(cfsim-testchain testchain.c)
target_link_libraries(cfsim-testchain PRIVATE cfsim_runtime cfsim_registry)
