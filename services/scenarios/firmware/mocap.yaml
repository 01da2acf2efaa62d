# cf2-firmware profile: firmware/hover with a motion-capture system (services/mocap) watching the
# vehicle: the `mocap` topic carries the true pose at 100 Hz (no offset, no noise unless set:
# mocap.noise_m, mocap.noise_deg, mocap.offset_*_m). The white-box object does not read it; with
# `object: crazyflie` and crtp.ext_pos = 1 or 2 the gateway sends each frame to the Crazyflie as
# its external position or pose (services/crtp/CRTP.md), and mocap.udp_port takes the frames of
# a real system (or cfsim-fakecf --mocap) instead of the run's State.
name: firmware/mocap
profile: cf2firmware
object: whitebox
clients: [trajectory, mocap]
run:
  rows: 1921
  start_x: 0
  start_y: 0
  start_z: 0.5
fw_trajectory:
  shape: hover
  center_z: 0.5
