#include "fw_params.h"

#include <string.h>

/* Fills a params struct from its table's defaults (the lead folds this into the runtime). */
#define TABLE(name, section, defs, type)                                                           \
  const cfs_param_table name = {section, defs, sizeof defs / sizeof defs[0], sizeof(type)}

/* The PID entries every loop has. KEY is the full key prefix ("fw_controller.rate_roll"), E the
 * error unit, O the output unit, W the loop's name in the help text. Gains are non-negative
 * (a negative gain turns the loop's feedback into positive feedback); a limit of 0 is none. The
 * derivative filter's cutoff must also be below half the loop rate (fw_lpf2p_design). */
#define PID_CORE(ST, F, KEY, W, E, O, KP, KI, KD, KFF, ILIM, FEN, FCUT)                            \
  CFS_PARAM_D(ST, F.kp, KEY "_kp", KP, (0, 1e6), W " proportional gain, " O " per " E),            \
      CFS_PARAM_D(ST, F.ki, KEY "_ki", KI, (0, 1e6), W " integral gain, " O " per (" E " s)"),     \
      CFS_PARAM_D(ST, F.kd, KEY "_kd", KD, (0, 1e6),                                               \
                  W " derivative gain (on the measurement), " O " per (" E "/s)"),                 \
      CFS_PARAM_D(ST, F.kff, KEY "_kff", KFF, (0, 1e6),                                            \
                  W " feed-forward gain on the setpoint, " O " per " E),                           \
      CFS_PARAM_D(ST, F.i_limit, KEY "_i_limit", ILIM, (0, 1e6),                                   \
                  W " clamp of the integral state, " E " s (0 = none)"),                           \
      CFS_PARAM_I(ST, F.d_filter_enable, KEY "_d_filter", FEN, (0, 1),                             \
                  W " lpf2p filter on the derivative: 1 on, 0 off"),                               \
      CFS_PARAM_D(ST, F.d_filter_cutoff_hz, KEY "_d_filter_cutoff", FCUT,                          \
                  (0, 50000, CFS_PARAM_MIN_OPEN), W " derivative filter cutoff, Hz")
#define PID_FULL(ST, F, KEY, W, E, O, KP, KI, KD, KFF, ILIM, OLIM, FEN, FCUT)                      \
  PID_CORE(ST, F, KEY, W, E, O, KP, KI, KD, KFF, ILIM, FEN, FCUT),                                 \
      CFS_PARAM_D(ST, F.output_limit, KEY "_output_limit", OLIM, (0, 1e6),                         \
                  W " clamp of the output, " O " (0 = none)")

/* ---- fw_controller ---------------------------------------------------------------------- */
#define CD(field, key, def, range, help)                                                           \
  CFS_PARAM_D(fw_controller_params, field, key, def, range, help)
#define CTL_PID(i, name, E, O, KP, KI, KD, ILIM, FCUT)                                             \
  PID_FULL(fw_controller_params, i, "fw_controller." name, name " PID", E, O, KP, KI, KD, 0.0,     \
           ILIM, 0.0, 0, FCUT)
static const cfs_param_def controller_defs[] = {
    CD(main_rate_hz, "fw_controller.main_rate_hz", 1000.0, (1, 100000),
       "stabilizer loop rate (the gyro data-ready clock), Hz"),
    CD(attitude_rate_hz, "fw_controller.attitude_rate_hz", 500.0, (1, 100000),
       "attitude and rate PID rate, Hz; must divide main_rate_hz"),
    CD(estimator_rate_hz, "fw_controller.estimator_rate_hz", 250.0, (1, 100000),
       "Mahony attitude estimator rate, Hz; must divide main_rate_hz"),
    CD(mahony.two_kp, "fw_controller.mahony_two_kp", 0.8, (0, 100),
       "Mahony 2 Kp (sensfusion6.kp), rad/s per unit of normalised gravity error"),
    CD(mahony.two_ki, "fw_controller.mahony_two_ki", 0.002, (-100, 100),
       "Mahony 2 Ki (sensfusion6.ki), rad/s^2 per unit error; <= 0 disables the integral"),
    CTL_PID(attitude[0], "attitude_roll", "deg", "deg/s", 6.0, 3.0, 0.0, 20.0, 15.0),
    CTL_PID(attitude[1], "attitude_pitch", "deg", "deg/s", 6.0, 3.0, 0.0, 20.0, 15.0),
    CTL_PID(attitude[2], "attitude_yaw", "deg", "deg/s", 6.0, 1.0, 0.35, 360.0, 15.0),
    CTL_PID(rate[0], "rate_roll", "deg/s", "int16 command", 250.0, 500.0, 2.5, 33.3, 30.0),
    CTL_PID(rate[1], "rate_pitch", "deg/s", "int16 command", 250.0, 500.0, 2.5, 33.3, 30.0),
    CTL_PID(rate[2], "rate_yaw", "deg/s", "int16 command", 120.0, 16.7, 0.0, 166.7, 30.0),
    CD(yaw_max_delta_deg, "fw_controller.yaw_max_delta", 0.0, (0, 360),
       "yaw-rate mode keeps the yaw setpoint within this of the yaw, deg (0 = off)"),
    CD(mixer.idle_thrust, "fw_controller.idle_thrust", 0.0, (0, 65535),
       "lowest motor ratio, 0..65535 (0: the cf2 auto-arms and forces idle thrust to 0)"),
};
#undef CTL_PID
#undef CD
TABLE(fw_controller_param_table, "fw_controller", controller_defs, fw_controller_params);

/* ---- fw_mahony: options of the Mahony update (its gains are fw_controller's) -------------- */
static const cfs_param_def mahony_defs[] = {
    CFS_PARAM_I(fw_mahony_params, fast_invsqrt, "fw_mahony.fast_invsqrt", 0, (0, 1),
                "1: normalise with the firmware's fast inverse square root, as the flashed "
                "firmware does (|q| settles near 0.9983); 0: exactly (keeps existing logs)"),
};
TABLE(fw_mahony_param_table, "fw_mahony", mahony_defs, fw_mahony_params);

/* ---- fw_sensors ------------------------------------------------------------------------- */
#define SD(field, key, def, range, help) CFS_PARAM_D(fw_imu_params, field, key, def, range, help)
static const cfs_param_def sensors_defs[] = {
    SD(sample_rate_hz, "fw_sensors.sample_rate_hz", 1000.0, (1, 100000), "IMU sample rate, Hz"),
    SD(gravity_ms2, "fw_sensors.gravity", 9.81, (0.1, 100),
       "one g of the accelerometer's unit, m/s^2 (equal to the plant's gravity: 1 g at rest)"),
    CFS_PARAM_I(fw_imu_params, noise_enable, "fw_sensors.noise", 1, (0, 1),
                "1: white noise and bias random walk on, 0: off (quantisation stays)"),
    CFS_PARAM_I(fw_imu_params, seed, "fw_sensors.seed", 1, (0, 9223372036854775807.0),
                "seed of the counter-based noise streams (keyed by seed, vehicle, sensor, tick)"),
    SD(gyro_noise_density_dps_rthz, "fw_sensors.gyro_noise_density", 0.014, (0, 10),
       "gyro white-noise density, deg/s/sqrt(Hz) (BMI088 typical); sigma = density/sqrt(dt)"),
    SD(gyro_bias_rw_dps_rts, "fw_sensors.gyro_bias_random_walk", 5e-4, (0, 10),
       "gyro bias random walk, deg/s per sqrt(s) (assumed; not in the datasheet)"),
    SD(gyro_bias_initial_dps[0], "fw_sensors.gyro_bias_x", 0.0, (-2000, 2000),
       "gyro x bias left after the start-up calibration, deg/s"),
    SD(gyro_bias_initial_dps[1], "fw_sensors.gyro_bias_y", 0.0, (-2000, 2000),
       "gyro y residual bias, deg/s"),
    SD(gyro_bias_initial_dps[2], "fw_sensors.gyro_bias_z", 0.0, (-2000, 2000),
       "gyro z residual bias, deg/s"),
    SD(gyro_lsb_dps, "fw_sensors.gyro_lsb", 4000.0 / 65536.0, (0, 10),
       "gyro quantisation step, deg/s per LSB (+-2000 deg/s in int16); 0 = none"),
    SD(gyro_lpf_cutoff_hz, "fw_sensors.gyro_lpf_cutoff", 80.0, (0, 50000, CFS_PARAM_MIN_OPEN),
       "gyro lpf2p cutoff, Hz"),
    SD(acc_noise_density_g_rthz, "fw_sensors.acc_noise_density", 175e-6, (0, 1),
       "accelerometer white-noise density, g/sqrt(Hz) (BMI088 typical); sigma = density/sqrt(dt)"),
    SD(acc_bias_rw_g_rts, "fw_sensors.acc_bias_random_walk", 5e-5, (0, 1),
       "accelerometer bias random walk, g per sqrt(s) (assumed)"),
    SD(acc_bias_initial_g[0], "fw_sensors.acc_bias_x", 0.0, (-24, 24),
       "accelerometer x residual bias, g"),
    SD(acc_bias_initial_g[1], "fw_sensors.acc_bias_y", 0.0, (-24, 24),
       "accelerometer y residual bias, g"),
    SD(acc_bias_initial_g[2], "fw_sensors.acc_bias_z", 0.0, (-24, 24),
       "accelerometer z residual bias, g"),
    SD(acc_lsb_g, "fw_sensors.acc_lsb", 48.0 / 65536.0, (0, 1),
       "accelerometer quantisation step, g per LSB (+-24 g in int16); 0 = none"),
    SD(acc_lpf_cutoff_hz, "fw_sensors.acc_lpf_cutoff", 30.0, (0, 50000, CFS_PARAM_MIN_OPEN),
       "accelerometer lpf2p cutoff, Hz"),
};
#undef SD
TABLE(fw_sensors_param_table, "fw_sensors", sensors_defs, fw_imu_params);

/* ---- fw_motor (the plant) --------------------------------------------------------------- */
static const char *const airframe_choices[] = {"cf21", "cf20", NULL};
#define MD(field, key, def, range, help) CFS_PARAM_D(fw_plant_params, field, key, def, range, help)
static const cfs_param_def motor_defs[] = {
    MD(motor.thrust_c0, "fw_motor.thrust_c0", -0.024765379, (-10, 10),
       "per-motor thrust fit f(V) constant, N (2.1+ props)"),
    MD(motor.thrust_c1, "fw_motor.thrust_c1", 0.065237935, (-10, 10),
       "thrust fit linear term, N/V"),
    MD(motor.thrust_c2, "fw_motor.thrust_c2", -0.026792505, (-10, 10),
       "thrust fit quadratic term, N/V^2"),
    MD(motor.thrust_c3, "fw_motor.thrust_c3", 0.006776789, (-10, 10),
       "thrust fit cubic term, N/V^3"),
    MD(motor.thrust_min_n, "fw_motor.thrust_min", 0.012817578393224994, (0, 10),
       "battery compensation dead zone: commands below this thrust give 0, N per motor"),
    MD(motor.thrust_max_n, "fw_motor.thrust_max", 0.12, (0.001, 10),
       "thrust a 65535 command asks for, N per motor"),
    MD(motor.battery_v, "fw_motor.battery_voltage", 3.9, (0.5, 10),
       "battery voltage under load, V (assumed constant; the firmware filter starts at 4.2)"),
    MD(motor.battery_filter_gain, "fw_motor.battery_filter_gain", 0.01, (0, 1),
       "firmware battery-voltage filter gain per 1 kHz tick, 1 (tau about 100 ms)"),
    MD(motor.battery_filter_init_v, "fw_motor.battery_filter_initial", 4.2, (0, 10),
       "initial value of the filtered battery voltage, V"),
    MD(motor.battery_min_v, "fw_motor.battery_min_voltage", 2.0, (0, 10),
       "below this filtered voltage the compensation outputs 0, V"),
    CFS_PARAM_I(fw_plant_params, motor.pwm_bits, "fw_motor.pwm_bits", 8, (0, 16),
                "motor PWM resolution, bits (duty = (ratio >> (16 - bits)) / 2^bits); 0 = "
                "continuous ratio / 65535"),
    MD(motor.lag_time_constant_s, "fw_motor.lag_time_constant", 0.03, (0, 10),
       "first-order motor and propeller thrust lag, s (assumed; the firmware gives none); 0 = "
       "none"),
    MD(motor.thrust_to_torque_m, "fw_motor.thrust_to_torque", 0.0069929, (0, 1),
       "yaw reaction torque per N of thrust, N m/N (2.1+ props)"),
    MD(motor.arm_length_m, "fw_motor.arm_length", 0.046, (0.001, 1),
       "centre to motor axis, m (motors at +-arm/sqrt 2 on x and y)"),
    MD(ground_effect.rotor_radius_m, "fw_motor.rotor_radius", 0.0225, (0, 1),
       "propeller radius for the ground effect, m"),
    MD(ground_effect.max_gain, "fw_motor.ground_effect_max_gain", 1.5, (1, 10),
       "cap of the ground-effect thrust ratio 1/(1 - (R/4h)^2), 1; 1 disables it"),
    MD(ground_effect.ground_height_m, "fw_motor.ground_height", 0.0, (-10000, 10000),
       "world z of the ground, m"),
    /* off for the profile's scenarios (they start in the air and never touch the ground, and
     * their logs stay as they were); cfsim-fakecf turns it on: a Crazyflie waits on the floor */
    CFS_PARAM_I(fw_plant_params, floor, "fw_motor.floor", 0, (0, 1),
                "1: the vehicle cannot sink below fw_motor.ground_height and rests there, level"),
    CFS_PARAM_E(fw_plant_params, airframe, "fw_motor.airframe", FW_AIRFRAME_CF21, airframe_choices,
                "mass and inertia set of the rigid body: cf21 or cf20"),
    MD(cf21.mass_kg, "fw_motor.cf21_mass", 0.029, (0.001, 10), "CF2.1 mass (firmware CF_MASS), kg"),
    MD(cf21.inertia_kgm2[0], "fw_motor.cf21_ixx", 1.70421e-5, (1e-8, 1),
       "CF2.1 roll inertia (CF2.0 value scaled by mass), kg m^2"),
    MD(cf21.inertia_kgm2[1], "fw_motor.cf21_iyy", 1.71285e-5, (1e-8, 1),
       "CF2.1 pitch inertia, kg m^2"),
    MD(cf21.inertia_kgm2[2], "fw_motor.cf21_izz", 3.00921e-5, (1e-8, 1),
       "CF2.1 yaw inertia, kg m^2"),
    MD(cf20.mass_kg, "fw_motor.cf20_mass", 0.0282, (0.001, 10),
       "CF2.0 mass (Bitcraze Gazebo model: 25 g body + 4 x 0.8 g props), kg"),
    MD(cf20.inertia_kgm2[0], "fw_motor.cf20_ixx", 1.6572e-5, (1e-8, 1),
       "CF2.0 roll inertia, kg m^2"),
    MD(cf20.inertia_kgm2[1], "fw_motor.cf20_iyy", 1.6656e-5, (1e-8, 1),
       "CF2.0 pitch inertia, kg m^2"),
    MD(cf20.inertia_kgm2[2], "fw_motor.cf20_izz", 2.9262e-5, (1e-8, 1),
       "CF2.0 yaw inertia, kg m^2"),
    MD(gravity_ms2, "fw_motor.gravity", 9.81, (0, 100),
       "gravitational acceleration along -z, m/s^2"),
    MD(rate_hz, "fw_motor.rate_hz", 1000.0, (1, 100000),
       "plant step rate (motor lag, rigid body), Hz"),
};
#undef MD
TABLE(fw_motor_param_table, "fw_motor", motor_defs, fw_plant_params);

/* ---- fw_position ------------------------------------------------------------------------ */
#define PD(field, key, def, range, help)                                                           \
  CFS_PARAM_D(fw_position_params, field, key, def, range, help)
#define POS_PID(i, name, E, O, KP, KI)                                                             \
  PID_CORE(fw_position_params, i, "fw_position." name, name " PID", E, O, KP, KI, 0.0, 0.0,        \
           5000.0, 1, 20.0)
static const cfs_param_def position_defs[] = {
    PD(rate_hz, "fw_position.rate_hz", 100.0, (1, 100000),
       "position and velocity PID rate, Hz; must divide fw_controller.main_rate_hz"),
    POS_PID(pos[0], "x", "m", "m/s", 2.0, 0.0),
    POS_PID(pos[1], "y", "m", "m/s", 2.0, 0.0),
    POS_PID(pos[2], "z", "m", "m/s", 2.0, 0.5),
    POS_PID(vel[0], "vx", "m/s", "deg", 25.0, 1.0),
    POS_PID(vel[1], "vy", "m/s", "deg", 25.0, 1.0),
    POS_PID(vel[2], "vz", "m/s", "thrust command / thrust_scale", 25.0, 15.0),
    PD(thrust_base, "fw_position.thrust_base", 36000.0, (0, 65535),
       "hover thrust feed-forward, per-motor command 0..65535"),
    PD(thrust_min, "fw_position.thrust_min", 20000.0, (0, 65535),
       "lowest thrust command of the velocity loop, 0..65535"),
    PD(thrust_scale, "fw_position.thrust_scale", 1000.0, (0, 1e6),
       "thrust command per vz PID output unit, 1"),
    PD(roll_limit_deg, "fw_position.roll_limit", 20.0, (0, 90), "clamp of the roll demand, deg"),
    PD(pitch_limit_deg, "fw_position.pitch_limit", 20.0, (0, 90), "clamp of the pitch demand, deg"),
    PD(rp_limit_overhead, "fw_position.rp_limit_overhead", 1.1, (0, 10),
       "vx/vy PID output limit = this x the roll/pitch limit, 1"),
    PD(vel_max_ms[0], "fw_position.x_vel_max", 1.0, (0, 100),
       "x position PID output limit base, m/s"),
    PD(vel_max_ms[1], "fw_position.y_vel_max", 1.0, (0, 100),
       "y position PID output limit base, m/s"),
    PD(vel_max_ms[2], "fw_position.z_vel_max", 1.0, (0, 100),
       "z position PID output limit base, m/s"),
    PD(vel_max_overhead, "fw_position.vel_max_overhead", 1.1, (0, 10),
       "position PID output limit = this x the velocity limit, 1"),
    PD(z_vel_max_floor_ms, "fw_position.z_vel_max_floor", 0.5, (0, 100),
       "the z position PID limit base is at least this, m/s"),
};
#undef POS_PID
#undef PD
TABLE(fw_position_param_table, "fw_position", position_defs, fw_position_params);

/* ---- fw_trajectory ---------------------------------------------------------------------- */
#define TD(field, key, def, range, help)                                                           \
  CFS_PARAM_D(fw_trajectory_params, field, key, def, range, help)
static const cfs_param_def trajectory_defs[] = {
    CFS_PARAM_E(fw_trajectory_params, shape, "fw_trajectory.shape", FW_TRAJECTORY_HOVER,
                fw_trajectory_shape_names, "hover, helix, figure_eight, yaw_step or roll_step"),
    TD(center_m[0], "fw_trajectory.center_x", 0.0, (-10000, 10000), "centre / hover point x, m"),
    TD(center_m[1], "fw_trajectory.center_y", 0.0, (-10000, 10000), "centre / hover point y, m"),
    TD(center_m[2], "fw_trajectory.center_z", 0.5, (-10000, 10000), "centre / hover point z, m"),
    TD(yaw_deg, "fw_trajectory.yaw", 0.0, (-360, 360), "initial yaw setpoint, deg"),
    TD(period_s, "fw_trajectory.period", 10.0, (0.01, 1e5), "helix lap and figure-eight period, s"),
    TD(helix_radius_m, "fw_trajectory.helix_radius", 0.5, (0, 1000), "helix radius, m"),
    TD(helix_climb_ms, "fw_trajectory.helix_climb_rate", 0.05, (-100, 100),
       "helix climb rate, m/s"),
    TD(helix_yaw_rate_dps, "fw_trajectory.helix_yaw_rate", 36.0, (-3600, 3600),
       "constant yaw rate along the helix, deg/s"),
    TD(eight_amplitude_m[0], "fw_trajectory.eight_amplitude_x", 1.0, (0, 1000),
       "figure-eight x amplitude, m"),
    TD(eight_amplitude_m[1], "fw_trajectory.eight_amplitude_y", 0.5, (0, 1000),
       "figure-eight y amplitude (lobe half-width), m"),
    TD(eight_amplitude_m[2], "fw_trajectory.eight_amplitude_z", 0.2, (0, 1000),
       "figure-eight z amplitude: rises by 2 x this at the lobe ends, m"),
    TD(eight_yaw_amplitude_deg, "fw_trajectory.eight_yaw_amplitude", 45.0, (0, 360),
       "yaw swing along the figure eight, deg"),
    TD(step_time_s, "fw_trajectory.step_time", 2.0, (0, 1e6), "time of the yaw step, s"),
    TD(step_yaw_deg, "fw_trajectory.step_yaw", 90.0, (-360, 360), "size of the yaw step, deg"),
    TD(step_roll_deg, "fw_trajectory.step_roll", 10.0, (-90, 90),
       "roll_step: the roll setpoint after step_time, deg"),
    TD(step_thrust, "fw_trajectory.step_thrust", 0.0, (0, 65535),
       "roll_step: 0 holds z at center_z (a z-distance setpoint); else this thrust (legacy)"),
};
#undef TD
TABLE(fw_trajectory_param_table, "fw_trajectory", trajectory_defs, fw_trajectory_params);

void fw_controller_params_default(fw_controller_params *p) {
  cfs_params_default(&fw_controller_param_table, p);
  cfs_params_default(&fw_mahony_param_table, &p->mahony);
}
void fw_sensors_params_default(fw_imu_params *p) {
  cfs_params_default(&fw_sensors_param_table, p);
}
void fw_motor_params_default(fw_plant_params *p) {
  cfs_params_default(&fw_motor_param_table, p);
}
void fw_position_params_default(fw_position_params *p) {
  cfs_params_default(&fw_position_param_table, p);
}
void fw_trajectory_params_default(fw_trajectory_params *p) {
  cfs_params_default(&fw_trajectory_param_table, p);
}

void fw_params_default(fw_params *p) {
  fw_controller_params_default(&p->controller);
  fw_sensors_params_default(&p->sensors);
  fw_motor_params_default(&p->plant);
  fw_position_params_default(&p->position);
  fw_trajectory_params_default(&p->trajectory);
}

const fw_airframe_params *fw_plant_airframe(const fw_plant_params *p) {
  return p->airframe == FW_AIRFRAME_CF20 ? &p->cf20 : &p->cf21;
}
