add_executable(cfsim-recorder main.c)
target_link_libraries(cfsim-recorder PRIVATE cfsim_runtime cfsim_registry)
