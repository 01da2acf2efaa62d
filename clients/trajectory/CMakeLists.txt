# Pure model code of the agnostic trajectory node (no DDS).
cfsim_model_library(cfsim_trajectory_model trajectory.c)
target_include_directories(cfsim_trajectory_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                         ${CMAKE_SOURCE_DIR}/services/runtime)
target_link_libraries(cfsim_trajectory_model PUBLIC cfsim_paper_pid cfsim_param m)

# The DDS participant: a thin adapter over the model, and its one-line executable.
add_library(cfsim_trajectory_service STATIC trajectory_service.c)
target_link_libraries(cfsim_trajectory_service PUBLIC cfsim_trajectory_model cfsim_firmware_model
                      cfsim_runtime)
add_executable(cfsim-trajectory main.c)
# its own service only (its cfs_service comes from its registry line into the adapter library)
target_link_libraries(cfsim-trajectory PRIVATE cfsim_trajectory_service)
