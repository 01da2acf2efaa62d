# Pure model code of the motion-capture sensor (no DDS, no sockets).
cfsim_model_library(cfsim_mocap_model mocap.c)
target_include_directories(cfsim_mocap_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                    ${CMAKE_SOURCE_DIR}/services/runtime)
target_link_libraries(cfsim_mocap_model PUBLIC cfsim_firmware_model cfsim_param m)

# The DDS participant: a thin adapter over the model (and the UDP source), and its program.
add_library(cfsim_mocap_service STATIC mocap_service.c)
target_link_libraries(cfsim_mocap_service PUBLIC cfsim_mocap_model cfsim_attitude_math
                      cfsim_gateway_wire cfsim_runtime)
add_executable(cfsim-mocap main.c)
# its own service only (its cfs_service comes from its registry line into the adapter library)
target_link_libraries(cfsim-mocap PRIVATE cfsim_mocap_service)
