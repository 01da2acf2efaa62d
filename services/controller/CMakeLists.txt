# Pure model code of the onboard controller (no DDS). The generic PID is its own library because
# the trajectory client uses it too.
cfsim_model_library(cfsim_paper_pid paper_pid.c)
target_include_directories(cfsim_paper_pid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

cfsim_model_library(cfsim_controller_model controller_params.c attitude_controller.c
                                          power_distribution.c)
target_include_directories(cfsim_controller_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                         ${CMAKE_SOURCE_DIR}/services/runtime)
target_link_libraries(cfsim_controller_model PUBLIC cfsim_paper_pid cfsim_param)

# The DDS participant: a thin adapter over the model, and its one-line executable.
add_library(cfsim_controller_service STATIC controller_service.c)
target_link_libraries(cfsim_controller_service PUBLIC cfsim_controller_model cfsim_firmware_model cfsim_runtime)
add_executable(cfsim-controller main.c)
# its own service only (its cfs_service comes from its registry line into the adapter library)
target_link_libraries(cfsim-controller PRIVATE cfsim_controller_service)
