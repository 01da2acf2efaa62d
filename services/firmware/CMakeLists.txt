# The cf2-firmware profile's pure model code (no DDS): the firmware's estimation and control
# chain, its sensors and motors, and a Bullet plant. The DDS adapters link these libraries.
cfsim_model_library(cfsim_firmware_model
    fw_lpf2p.c fw_pid.c fw_rng.c fw_imu.c fw_mahony.c fw_mixer.c fw_motor.c fw_ground_effect.c
    fw_attitude.c fw_position.c fw_controller.c fw_stabilizer.c fw_trajectory.c fw_params.c)
target_include_directories(cfsim_firmware_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                       ${CMAKE_SOURCE_DIR}/services/runtime)
target_link_libraries(cfsim_firmware_model PUBLIC cfsim_attitude_math cfsim_param m)

# The rigid body: the firmware motors and ground effect on the physics service's Bullet world.
cfsim_model_library(cfsim_firmware_plant fw_plant.c)
target_link_libraries(cfsim_firmware_plant PUBLIC cfsim_firmware_model cfsim_physics_model)
