# cfsim-launch, one file per concern (main.c says which); the library lets the unit tests
# (tests/launcher) reach the parts.
add_library(cfsim_launch_parts STATIC options.c rundir.c hosts.c secure.c fused.c supervise.c)
target_include_directories(cfsim_launch_parts PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cfsim_launch_parts PUBLIC cfsim_services cfsim_runtime cfsim_registry)
add_executable(cfsim-launch main.c)
target_link_libraries(cfsim-launch PRIVATE cfsim_launch_parts)
