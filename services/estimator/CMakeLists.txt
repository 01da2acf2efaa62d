# Pure model code of the attitude estimator (no DDS).
cfsim_model_library(cfsim_estimator_model mahony.c)
target_include_directories(cfsim_estimator_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                        ${CMAKE_SOURCE_DIR}/services/runtime)
target_link_libraries(cfsim_estimator_model PUBLIC cfsim_param m)

# The DDS participant: a thin adapter over the model, and its one-line executable.
add_library(cfsim_estimator_service STATIC estimator_service.c)
target_link_libraries(cfsim_estimator_service PUBLIC cfsim_estimator_model cfsim_firmware_model cfsim_runtime)
add_executable(cfsim-estimator main.c)
# its own service only (its cfs_service comes from its registry line into the adapter library)
target_link_libraries(cfsim-estimator PRIVATE cfsim_estimator_service)
