# Pure model code of the white-box physics (no DDS). The DDS service adapter links these.
cfsim_model_library(cfsim_attitude_math attitude_math.c)
target_include_directories(cfsim_attitude_math PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                      ${CMAKE_SOURCE_DIR}/services/runtime)
target_link_libraries(cfsim_attitude_math PUBLIC m)

cfsim_model_library(cfsim_physics_model rotor.c physics_model.c bullet_world.cpp)
target_include_directories(cfsim_physics_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                      ${CMAKE_SOURCE_DIR}/services/runtime)
target_link_libraries(cfsim_physics_model PUBLIC cfsim_attitude_math cfsim_param PkgConfig::BULLET m)

# The DDS participant: a thin adapter over the model, and its one-line executable.
add_library(cfsim_physics_service STATIC physics_service.c)
target_link_libraries(cfsim_physics_service PUBLIC cfsim_physics_model cfsim_firmware_plant cfsim_runtime)
add_executable(cfsim-physics main.c)
# its own service only (its cfs_service comes from its registry line into the adapter library)
target_link_libraries(cfsim-physics PRIVATE cfsim_physics_service)
