# cmocka unit tests of the DDS-free runtime: the lockstep rule, the plan, the executor core,
# scenarios, parameter tables and the participant lineup.
cfsim_unit_tests(runtime 60
    test_sched:cfsim_core
    test_plan:cfsim_core
    test_param:cfsim_core
    test_lineup:cfsim_core
    test_scenario:cfsim_registry
    test_scenario_write:cfsim_core
    test_episode:cfsim_core
    test_outputs_check:cfsim_runtime
    test_core:cfsim_runtime)
