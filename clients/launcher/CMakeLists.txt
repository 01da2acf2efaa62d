add_executable(cfsim-launch main.c supervise.c)
target_link_libraries(cfsim-launch PRIVATE cfsim_services cfsim_runtime cfsim_registry)
