# cmocka unit tests of the paper-2022 model parts, and the single-process reference loop.
set(MODEL_TESTS
    test_paper_pid:cfsim_paper_pid
    test_controller:cfsim_controller_model
    test_attitude_math:cfsim_attitude_math
    test_rotor:cfsim_physics_model
    test_physics_model:cfsim_physics_model:cfsim_core
    test_sensors:cfsim_sensors_model
    test_mahony:cfsim_estimator_model
    test_trajectory:cfsim_trajectory_model)
foreach(entry ${MODEL_TESTS})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(SUBLIST parts 1 -1 lib)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.c)
    add_executable(${name} ${name}.c)
    target_link_libraries(${name} PRIVATE ${lib} PkgConfig::CMOCKA m)
    add_test(NAME model.${name} COMMAND ${name})
    set_tests_properties(model.${name} PROPERTIES TIMEOUT 60 LABELS unit)
  endif()
endforeach()

add_executable(test_paper_loop test_paper_loop.c)
target_link_libraries(test_paper_loop PRIVATE cfsim_physics_model cfsim_controller_model
                                              cfsim_sensors_model cfsim_estimator_model
                                              cfsim_trajectory_model PkgConfig::CMOCKA m)
target_compile_definitions(test_paper_loop PRIVATE CFSIM_REFERENCE_DIR="${CFSIM_REFERENCE_DIR}")
add_test(NAME model.test_paper_loop COMMAND test_paper_loop)
set_tests_properties(model.test_paper_loop PROPERTIES TIMEOUT 300 LABELS unit)
