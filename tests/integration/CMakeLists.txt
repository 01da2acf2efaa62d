# Integration tests: real processes on loopback DDS (inside a private network namespace where
# allowed), launched by the launcher or by hand.
add_executable(cfsim-testchain testchain.c)
target_link_libraries(cfsim-testchain PRIVATE cfsim_runtime cfsim_registry)
add_executable(chain_ref chain_ref.c)

function(cfsim_integration_test name script timeout)
  add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${timeout} LABELS integration
    ENVIRONMENT "CFSIM_BIN=${CFSIM_BIN_DIR};CFSIM_SRC=${CMAKE_SOURCE_DIR}")
endfunction()

cfsim_integration_test(runtime_chain_reference test_chain.sh 120)

# Issue 3 acceptance: the distributed white-box object against the references, row by row.
function(cfsim_paper_object_test name)
  add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_paper_object.sh ${ARGN})
  set_tests_properties(${name} PROPERTIES TIMEOUT 180 LABELS integration
    ENVIRONMENT "CFSIM_BIN=${CFSIM_BIN_DIR};CFSIM_SRC=${CMAKE_SOURCE_DIR}")
endfunction()
set(REF ${CFSIM_REFERENCE_DIR})
cfsim_paper_object_test(whitebox_line_reference paper/line
  ${REF}/reference-line-paper2022.csv wb)
cfsim_paper_object_test(whitebox_lemniscate_authors_log paper/lemniscate
  ${REF}/seed-log-lemniscate-f82ce74.csv run1)
cfsim_paper_object_test(whitebox_line_head_authors_log paper/line
  ${REF}/seed-log-line-head-51f614d.csv run1
  --set physics.thrust_map=offset --set controller.attitude_source=truth
  --set trajectory.rows=1751)
cfsim_paper_object_test(ode_line_reference paper/line
  ${REF}/reference-line-paper2022.csv ode --set object=ode)
cfsim_paper_object_test(ode_lemniscate_authors_log paper/lemniscate
  ${REF}/seed-log-lemniscate-f82ce74.csv run2 --set object=ode)

# Issue 5: the fused runner is bit-identical to the distributed run.
cfsim_integration_test(fused_equals_distributed test_fused.sh 400)
cfsim_integration_test(runtime_kill9 test_kill9.sh 60)
# Issue 17: kill -9 and SIGSTOP of random processes at random moments (seeded), and busy loops
# beside a set of runs (no false abort). Both run alone: one measures, the other loads.
cfsim_integration_test(fault_injection test_faults.sh 240)
cfsim_integration_test(contention_soak test_contention.sh 300)
cfsim_integration_test(runtime_refusals test_refusals.sh 90)
# Issue 17: the stall watchdog blames the hung participant, not one waiting for it.
cfsim_integration_test(stall_blame test_stall_blame.sh 90)
cfsim_integration_test(cli test_cli.sh 120)

# Issue 7: multi-host over network namespaces (unicast LAN configuration), and docker/.
cfsim_integration_test(multihost_namespaces test_multihost.sh 420)
cfsim_integration_test(docker_compose test_docker.sh 120)

# Issue 8: the cf2-firmware profile as lockstep processes, every firmware/* scenario.
cfsim_integration_test(firmware_profile test_firmware.sh 120)
# Issue 6: a service replaced by cfsim-gateway plus cfsim-device (lockstep bit-identical, faults,
# failures, real time).
cfsim_integration_test(gateway_lockstep test_gateway.sh 180)
cfsim_integration_test(gateway_failures test_gateway_failures.sh 60)
cfsim_integration_test(gateway_realtime test_gateway_realtime.sh 150)
# 77: every flight's answers came late on a loaded machine, so nothing was judged (it says so)
set_tests_properties(gateway_realtime PROPERTIES SKIP_RETURN_CODE 77)

# Issue 6, the CRTP object: object crazyflie against cfsim-fakecf in real time; its safety
# (zero thrust then stop when the run dies) and refusals.
cfsim_integration_test(crtp_realtime test_crtp_realtime.sh 240)
# 77: every flight ran on a loaded machine, so nothing was judged (the test says so)
set_tests_properties(crtp_realtime PROPERTIES SKIP_RETURN_CODE 77)
cfsim_integration_test(crtp_safety test_crtp_safety.sh 150)
# Issue 18: the high-level commander path of object crazyflie, decoded as the firmware reads it.
cfsim_integration_test(crtp_high_level test_crtp_high_level.sh 120)
# 77: the flight fell behind the wall clock, so its tracking was not judged (the test says so)
set_tests_properties(crtp_high_level PROPERTIES SKIP_RETURN_CODE 77)
# Issue 18: the external-pose path of object crazyflie from a motion-capture system, decoded as
# the firmware reads it, and the flight on it.
foreach(mode pose position)
  add_test(NAME crtp_mocap_${mode}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_crtp_mocap.sh ${mode})
  set_tests_properties(crtp_mocap_${mode} PROPERTIES TIMEOUT 120 LABELS integration
    ENVIRONMENT "CFSIM_BIN=${CFSIM_BIN_DIR};CFSIM_SRC=${CMAKE_SOURCE_DIR}"
    SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endforeach()
cfsim_integration_test(mocap_identity test_mocap_identity.sh 120)

# Issue 9: signals stop every process within 2 s and leave a closed log.
cfsim_integration_test(signals test_signals.sh 60)
cfsim_integration_test(same_tag_refused test_same_tag.sh 120)
cfsim_integration_test(observer_at_startup test_observer_startup.sh 180)
# Issue 5: the thinned and log streams carry what they should (an observer counts them).
cfsim_integration_test(derived_streams test_streams.sh 120)

# Issue 9 (DDS Security): --secure equals the plain run; outsiders, under-privileged, expired and
# foreign identities are refused, the run unaffected.
cfsim_integration_test(secure_dds test_secure.sh 240)

# Tests that measure wall-clock behaviour (detection within 1-2 s, real-time pacing) run alone,
# so a neighbouring test cannot starve them on a 2-core machine.
set_tests_properties(runtime_kill9 fault_injection contention_soak signals multihost_namespaces
                     gateway_realtime crtp_realtime
                     crtp_safety crtp_high_level
                     PROPERTIES RUN_SERIAL TRUE)

# Issue 7: external DDS clients on Fast DDS (clients/fastdds; built when Fast DDS is found).
cfsim_integration_test(fastdds_observe test_fastdds_observe.sh 120)
cfsim_integration_test(fastdds_trajectory_identical_log test_fastdds_trajectory.sh 240)
cfsim_integration_test(late_joiner test_late_joiner.sh 120)

# Issue 10: episodes, libcfsim-client and its Python binding.
cfsim_integration_test(client_episodes test_client.sh 180)
# Issue 21: the vector environment flies the distributed run's episodes bit for bit.
cfsim_integration_test(vec_env_identical test_vec_env.sh 180)
# Issue 21: the cfsim package's Gymnasium environments (vector, single, lockstep: the same).
cfsim_integration_test(gym_env test_gym_env.sh 180)
# Issue 21: a hover policy trained on the vector environment (numpy CEM, small budget), flown
# from its file fused, in lockstep, on the ODE object and against cfsim-fakecf in real time.
cfsim_integration_test(hover_policy test_hover_policy.sh 240)
# 77: the Crazyflie flight fell behind the wall clock on a loaded machine each time (it says so)
set_tests_properties(hover_policy PROPERTIES RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
set_tests_properties(late_joiner PROPERTIES RUN_SERIAL TRUE) # joins 2.5 s into a paced run
# Issue 10: the example policy search learns a hover and flies it on the ODE object and, over
# CRTP, against cfsim-fakecf (a small search budget; real time for the Crazyflie flight).
cfsim_integration_test(client_hover_search test_hover_search.sh 240)
set_tests_properties(client_hover_search PROPERTIES RUN_SERIAL TRUE)
