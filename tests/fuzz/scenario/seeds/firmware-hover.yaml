# cf2-firmware profile: hover at (0, 0, 0.5) m, yaw 0, with IMU noise (seed run.seed). The
# firmware's chain as lockstep processes: fw_plant 1 kHz, fw_imu 1 kHz, Mahony 250 Hz,
# attitude and rate PIDs 500 Hz, mixer 1 kHz, position and velocity PIDs 100 Hz (the client).
# 8 s in rows of 240 Hz.
name: firmware/hover
profile: cf2firmware
object: whitebox
clients: [trajectory]
run:
  rows: 1921
  start_x: 0
  start_y: 0
  start_z: 0.5
fw_trajectory:
  shape: hover
  center_z: 0.5
