# cmocka unit tests of the cf2-firmware profile's model parts, and a single-process closed loop.

set(FIRMWARE_TESTS
    test_fw_lpf2p:cfsim_firmware_model
    test_fw_pid:cfsim_firmware_model
    test_fw_rng:cfsim_firmware_model
    test_fw_imu:cfsim_firmware_model
    test_fw_mahony:cfsim_firmware_model
    test_fw_mixer:cfsim_firmware_model
    test_fw_motor:cfsim_firmware_model
    test_fw_controller:cfsim_firmware_model
    test_fw_params:cfsim_firmware_model:cfsim_core
    test_fw_trajectory:cfsim_firmware_model
    test_fw_closed_loop:cfsim_firmware_plant)
foreach(entry ${FIRMWARE_TESTS})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(SUBLIST parts 1 -1 lib)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE ${lib} PkgConfig::CMOCKA m)
  add_test(NAME firmware.${name} COMMAND ${name})
  set_tests_properties(firmware.${name} PROPERTIES TIMEOUT 120 LABELS unit)
endforeach()
