add_executable(cfsim-timemaster main.c)
target_link_libraries(cfsim-timemaster PRIVATE cfsim_runtime cfsim_registry)
