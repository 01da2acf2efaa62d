#include "crtp_params.h"

#include <stddef.h>

#define P(field, key, def, range, help) CFS_PARAM_D(crtp_params, field, key, def, range, help)
static const cfs_param_def defs[] = {
    /* 400 Hz: the trajectory's 48 Hz setpoints are taken within 2.5 ms and the base clock
     * stays LCM(400, 48, 240) = 1200 Hz, that of the white-box run */
    P(rate_hz, "crtp.rate_hz", 400, (1, 10000),
      "setpoints taken (a new one sent at once) and pose published at this rate, Hz"),
    /* the supervisor levels out a setpoint older than 0.5 s (docs/model/cf2-firmware.md 4.2): a
     * stream at 50-100 Hz as a ground station sends (section 10, item 8) */
    P(stream_hz, "crtp.stream_hz", 100, (1, 10000),
      "the current setpoint is resent at this rate, Hz"),
    /* a Crazyradio link polls with null packets about this often anyway
     * (docs/model/cf2-firmware.md 11.1): a cap for bursts; 1 ms keeps a new setpoint right after a
     * keep-alive from waiting long */
    P(max_send_hz, "crtp.max_send_hz", 1000, (1, 100000),
      "no two setpoint packets closer than 1/this (a new setpoint sooner waits), Hz"),
    P(log_period_ms, "crtp.log_period_ms", 10, (1, 2550),
      "period of the pose and attitude log blocks, ms"),
    /* rLimit = pLimit = 20 deg, the firmware's own tilt limit (docs/model/cf2-firmware.md 6.4) */
    P(max_tilt_deg, "crtp.max_tilt_deg", 20, (0, 90),
      "largest |roll| and |pitch| sent, deg (clamped)"),
    /* the firmware's largest yaw-rate command scale (CPPM, docs/model/cf2-firmware.md 4.4) */
    P(max_yaw_rate_dps, "crtp.max_yaw_rate_dps", 400, (0, 3600), "largest |yaw rate| sent, deg/s"),
    P(thrust_max, "crtp.thrust_max", 65535, (0, 65535),
      "largest thrust sent, PWM (firmware caps at 60000)"),
    P(connect_timeout_s, "crtp.connect_timeout_s", 3, (0.1, 60),
      "each request while connecting is answered within this time, or the object refuses, s"),
    P(watchdog_s, "crtp.watchdog_s", 0.1, (0.01, 60),
      "no step from the run for this long: zero thrust until steps resume, s"),
    P(zero_thrust_s, "crtp.zero_thrust_s", 0.1, (0, 60),
      "zero thrust streamed when the run ends, before the stop setpoint, s"),
    P(data_timeout_s, "crtp.data_timeout_s", 0.5, (0.01, 60),
      "no log data for this long fails the step (lost Crazyflie), s"),
    /* the Crazyflie's own planner and position controller fly the trajectory's points: the path
     * a ground station uses with the high-level commander (CRTP.md) */
    P(high_level, "crtp.high_level", 0, (0, 1),
      "1: each new Setpoint target (and yaw) is sent as a high-level go_to; 0: legacy RPYT"),
    /* a few of the trajectory's 48 Hz periods: the planner replans from its current goal at each
     * new point, with that goal's velocity and acceleration, so the path stays smooth */
    P(hl_go_to_s, "crtp.hl_go_to_s", 0.1, (0.01, 60),
      "duration of each high-level go_to (crtp.high_level = 1), s"),
    /* the motion-capture path of a ground station (cflib's send_extpos / send_extpose): every
     * new frame of the `mocap` topic goes to the Crazyflie, which then flies on it (its Kalman
     * estimator is selected at connect) */
    P(ext_pos, "crtp.ext_pos", 0, (0, 2),
      "0: no external position; 1: each new `mocap` frame sent as the external position "
      "(port 6 ch 0); 2: as the external pose (port 6 ch 1: position and quaternion)"),
};

const cfs_param_table crtp_param_table = {"crtp", defs, sizeof defs / sizeof defs[0],
                                          sizeof(crtp_params)};
