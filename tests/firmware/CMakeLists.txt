# cmocka unit tests of the cf2-firmware profile's model parts, and a single-process closed loop.

cfsim_unit_tests(firmware 120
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
