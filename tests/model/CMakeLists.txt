# cmocka unit tests of the paper-2022 model parts, and the single-process reference loop.
cfsim_unit_tests(model 60
    test_paper_pid:cfsim_paper_pid
    test_controller:cfsim_controller_model
    test_attitude_math:cfsim_attitude_math
    test_rotor:cfsim_physics_model
    test_physics_model:cfsim_physics_model:cfsim_core
    test_sensors:cfsim_sensors_model
    test_mahony:cfsim_estimator_model
    test_trajectory:cfsim_trajectory_model)

add_executable(test_paper_loop test_paper_loop.c)
target_link_libraries(test_paper_loop PRIVATE cfsim_physics_model cfsim_controller_model
                                              cfsim_sensors_model cfsim_estimator_model
                                              cfsim_trajectory_model PkgConfig::CMOCKA m)
target_compile_definitions(test_paper_loop PRIVATE CFSIM_REFERENCE_DIR="${CFSIM_REFERENCE_DIR}")
add_test(NAME model.test_paper_loop COMMAND test_paper_loop)
set_tests_properties(model.test_paper_loop PROPERTIES TIMEOUT 300 LABELS unit)
