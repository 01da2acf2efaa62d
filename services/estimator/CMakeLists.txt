# Pure model code of the attitude estimator (no DDS).
add_library(cfsim_estimator_model STATIC mahony.c)
target_include_directories(cfsim_estimator_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                        ${CMAKE_SOURCE_DIR}/services/runtime)
target_link_libraries(cfsim_estimator_model PUBLIC m)
