# Pure model code of the simulated IMU (no DDS).
add_library(cfsim_sensors_model STATIC sensors_params.c accelerometer.c gyro.c)
target_include_directories(cfsim_sensors_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                      ${CMAKE_SOURCE_DIR}/services/runtime)
target_link_libraries(cfsim_sensors_model PUBLIC cfsim_attitude_math m)
