# Pure model code of the simulated IMU (no DDS).
cfsim_model_library(cfsim_sensors_model sensors_params.c accelerometer.c gyro.c)
target_include_directories(cfsim_sensors_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                      ${CMAKE_SOURCE_DIR}/services/runtime)
target_link_libraries(cfsim_sensors_model PUBLIC cfsim_attitude_math cfsim_param m)

# The DDS participant: a thin adapter over the model, and its one-line executable.
add_library(cfsim_sensors_service STATIC sensors_service.c)
target_link_libraries(cfsim_sensors_service PUBLIC cfsim_sensors_model cfsim_firmware_model cfsim_runtime)
add_executable(cfsim-sensors main.c)
# its own service only (its cfs_service comes from its registry line into the adapter library)
target_link_libraries(cfsim-sensors PRIVATE cfsim_sensors_service)
