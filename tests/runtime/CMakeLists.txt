# cmocka unit tests of the DDS-free runtime: the lockstep rule, the plan, the executor core,
# scenarios, parameter tables and the participant lineup.
set(RUNTIME_TESTS
    test_sched:cfsim_core
    test_plan:cfsim_core
    test_param:cfsim_core
    test_lineup:cfsim_core
    test_scenario:cfsim_registry
    test_scenario_write:cfsim_core
    test_episode:cfsim_core
    test_outputs_check:cfsim_runtime
    test_core:cfsim_runtime)
foreach(entry ${RUNTIME_TESTS})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 lib)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE ${lib} PkgConfig::CMOCKA)
  add_test(NAME runtime.${name} COMMAND ${name})
  set_tests_properties(runtime.${name} PROPERTIES TIMEOUT 60 LABELS unit)
endforeach()
