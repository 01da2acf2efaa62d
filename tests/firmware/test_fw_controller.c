/* fw_position, fw_controller and fw_stabilizer: the velocity-error pitch demand of section 10,
 * body-yaw rotation, thrust law, rate gating, resets and the tick order (docs/model/cf2-firmware.md
 * 1, 6). */
#include "fw_test.h"

#include <string.h>

#include "fw_controller.h"
#include "fw_params.h"
#include "fw_position.h"
#include "fw_stabilizer.h"

static fw_setpoint position_setpoint(double x, double y, double z, double yaw) {
  fw_setpoint sp;
  memset(&sp, 0, sizeof sp);
  sp.position_m[0] = x;
  sp.position_m[1] = y;
  sp.position_m[2] = z;
  sp.attitude_deg[2] = yaw;
  sp.quat_xyzw[3] = 1.0;
  sp.mode.x = sp.mode.y = sp.mode.z = sp.mode.yaw = FW_MODE_ABS;
  return sp;
}

/* Roll/pitch angle, yaw rate, manual thrust: the legacy RPYT packet's modes. */
static fw_setpoint manual_setpoint(double thrust) {
  fw_setpoint sp;
  memset(&sp, 0, sizeof sp);
  sp.thrust = thrust;
  sp.quat_xyzw[3] = 1.0;
  sp.mode.roll = sp.mode.pitch = FW_MODE_ABS;
  sp.mode.yaw = FW_MODE_VELOCITY;
  return sp;
}

/* Section 10: a 1 m/s body-x velocity error gives 25 deg from the P term, the PID output limit
 * (22 deg) clips it and the final clamp gives -20 deg legacy pitch (nose down for +x). */
static void test_velocity_error_pitch_demand(void **state) {
  (void)state;
  fw_params p;
  fw_params_default(&p);
  fw_position_state s;
  fw_position_init(&p.position, &s);
  fw_setpoint sp = position_setpoint(0, 0, 0.5, 0);
  sp.mode.x = sp.mode.y = FW_MODE_VELOCITY;
  sp.velocity_ms[0] = 1.0;
  fw_state st;
  memset(&st, 0, sizeof st);
  st.position_m[2] = 0.5;
  fw_position_output out;
  fw_position_update(&p.position, &s, &sp, &st, &out);
  assert_near(s.vel[0].out_p, 25.0, 1e-12);
  assert_near(s.vel[0].out_i, 0.01, 1e-12);
  assert_near(out.pitch_deg, -20.0, 0);
  assert_near(out.roll_deg, 0.0, 0);
  /* -x error: nose up */
  fw_position_init(&p.position, &s);
  sp.velocity_ms[0] = -1.0;
  fw_position_update(&p.position, &s, &sp, &st, &out);
  assert_near(out.pitch_deg, 20.0, 0);
  /* +y velocity error: left bank (negative roll) */
  fw_position_init(&p.position, &s);
  sp.velocity_ms[0] = 0.0;
  sp.velocity_ms[1] = 0.5;
  fw_position_update(&p.position, &s, &sp, &st, &out);
  assert_near(out.roll_deg, -(25.0 * 0.5 + 0.005), 1e-12);
  /* a small error stays linear: 0.2 m/s -> 5 + 0.002 deg */
  fw_position_init(&p.position, &s);
  sp.velocity_ms[1] = 0.0;
  sp.velocity_ms[0] = 0.2;
  fw_position_update(&p.position, &s, &sp, &st, &out);
  assert_near(out.pitch_deg, -5.002, 1e-12);
  /* with the final clamp opened to 30 deg, the PID's own limit 1.1 x 20 = 22 deg appears */
  p.position.pitch_limit_deg = 30.0;
  p.position.rp_limit_overhead = 22.0 / 30.0;
  fw_position_init(&p.position, &s);
  sp.velocity_ms[0] = 1.0;
  fw_position_update(&p.position, &s, &sp, &st, &out);
  assert_near(out.pitch_deg, -22.0, 1e-12);
}

static void test_position_thrust_law(void **state) {
  (void)state;
  fw_params p;
  fw_params_default(&p);
  fw_position_state s;
  fw_position_init(&p.position, &s);
  fw_state st;
  memset(&st, 0, sizeof st);
  st.position_m[2] = 0.4;
  fw_setpoint sp = position_setpoint(0, 0, 0.5, 0);
  fw_position_output out;
  fw_position_update(&p.position, &s, &sp, &st, &out);
  /* vz_sp = 2 x 0.1 + 0.5 x 0.001 = 0.2005; thrust = 1000 (25 x 0.2005 + 15 x 0.002005) + 36000 */
  assert_near(out.velocity_sp_ms[2], 0.2005, 1e-12);
  assert_near(out.thrust, 1000.0 * (25.0 * 0.2005 + 15.0 * 0.002005) + 36000.0, 1e-9);
  /* far below: vz_sp limited to max(1.0, 0.5) x 1.1 = 1.1 m/s; 1000 (27.5 + 0.165) + 36000 */
  fw_position_init(&p.position, &s);
  st.position_m[2] = -5.0;
  fw_position_update(&p.position, &s, &sp, &st, &out);
  assert_near(out.velocity_sp_ms[2], 1.1, 0);
  assert_near(out.thrust, 63665.0, 1e-9);
  /* a 5 m/s climb demand: vz PID output limit floor(65535 / 2) / 1000 = 32.767 -> 68767,
   * clamped to 65535 */
  fw_position_init(&p.position, &s);
  sp.mode.z = FW_MODE_VELOCITY;
  sp.velocity_ms[2] = 5.0;
  fw_position_update(&p.position, &s, &sp, &st, &out);
  assert_near(out.velocity_sp_ms[2], 5.0, 0);
  assert_near(out.thrust, 65535.0, 0);
  p.position.thrust_base = 30000.0; /* now the limit itself shows: 32767 + 30000 */
  fw_position_init(&p.position, &s);
  fw_position_update(&p.position, &s, &sp, &st, &out);
  assert_near(out.thrust, 62767.0, 1e-9);
  p.position.thrust_base = 36000.0;
  sp.mode.z = FW_MODE_ABS;
  sp.velocity_ms[2] = 0.0;
  /* far above: the thrust floor 20000 */
  fw_position_init(&p.position, &s);
  st.position_m[2] = 5.0;
  fw_position_update(&p.position, &s, &sp, &st, &out);
  assert_near(out.velocity_sp_ms[2], -1.1, 0);
  assert_near(out.thrust, 20000.0, 0);
}

static void test_body_yaw_rotation(void **state) {
  (void)state;
  fw_params p;
  fw_params_default(&p);
  fw_position_state s;
  fw_position_init(&p.position, &s);
  fw_state st;
  memset(&st, 0, sizeof st);
  st.attitude_deg[2] = 90.0; /* facing world +y: world +x is on the right */
  fw_setpoint sp = position_setpoint(0.2, 0, 0, 90.0);
  fw_position_output out;
  fw_position_update(&p.position, &s, &sp, &st, &out);
  /* body-yaw frame: x_b = 0, y_b = -0.2 -> vy_sp = -0.4 -> roll = -(-(25 x 0.4 + 0.004)) */
  assert_near(out.velocity_sp_ms[0], 0.0, 1e-12);
  assert_near(out.velocity_sp_ms[1], -0.4, 1e-12);
  assert_near(out.roll_deg, 10.004, 1e-9); /* right side down, towards world +x */
  assert_near(out.pitch_deg, 0.0, 1e-9);
  /* a world velocity setpoint is rotated too, unless it is already in the body-yaw frame */
  fw_position_init(&p.position, &s);
  sp = position_setpoint(0, 0, 0, 90.0);
  sp.mode.x = sp.mode.y = FW_MODE_VELOCITY;
  sp.velocity_ms[1] = 0.2; /* world +y = body forward */
  fw_position_update(&p.position, &s, &sp, &st, &out);
  assert_near(out.velocity_sp_ms[0], 0.2, 1e-12);
  assert_near(out.velocity_sp_ms[1], 0.0, 1e-12);
  fw_position_init(&p.position, &s);
  sp.velocity_body = 1;
  fw_position_update(&p.position, &s, &sp, &st, &out);
  assert_near(out.velocity_sp_ms[0], 0.0, 0);
  assert_near(out.velocity_sp_ms[1], 0.2, 0);
}

static void test_rate_gating(void **state) {
  (void)state;
  /* RATE_DO_EXECUTE at 1 kHz: 500 Hz on even ticks, 250 Hz every 4th, 100 Hz every 10th */
  assert_false(fw_rate_due(1000, 500, 1));
  assert_true(fw_rate_due(1000, 500, 2));
  assert_false(fw_rate_due(1000, 250, 2));
  assert_true(fw_rate_due(1000, 250, 4));
  assert_false(fw_rate_due(1000, 100, 5));
  assert_true(fw_rate_due(1000, 100, 10));
  assert_int_equal(fw_rate_check(1000, 300), -1);
  assert_int_equal(fw_rate_check(1000, 0), -1);
  assert_int_equal(fw_rate_check(1000, 250), 0);
}

static void test_controller_holds_between_attitude_ticks(void **state) {
  (void)state;
  fw_params p;
  fw_params_default(&p);
  fw_controller_state s;
  fw_controller_init(&p, &s);
  fw_setpoint sp = manual_setpoint(30000.0);
  fw_state st;
  memset(&st, 0, sizeof st);
  fw_sensor_data sensors = {{0, 0, 0}, {0, 0, 1}};
  fw_control c;
  int16_t previous_roll = 0;
  for (uint64_t tick = 1; tick <= 8; tick++) {
    sensors.gyro_dps[0] = (double)tick; /* a roll rate changing every tick */
    fw_controller_step(&p, &s, &sp, &sensors, &st, tick, &c);
    if (tick == 1) {
      /* the manual thrust is taken on attitude ticks only: 0 until tick 2, which resets */
      assert_near(c.thrust, 0.0, 0);
      assert_int_equal(c.roll, 0);
    } else {
      assert_near(c.thrust, 30000.0, 0);
      if (tick % 2 == 0)
        assert_true(c.roll < previous_roll); /* a new, more negative command */
      else
        assert_int_equal(c.roll, previous_roll); /* held */
    }
    previous_roll = c.roll;
  }
  /* tick 2 from a fresh reset: 250 (-2) + 500 (-2 x 0.002) + 2.5 (-(2 - 0) / 0.002) = -3002 */
  fw_controller_init(&p, &s);
  sensors.gyro_dps[0] = 2.0;
  fw_controller_step(&p, &s, &sp, &sensors, &st, 1, &c);
  fw_controller_step(&p, &s, &sp, &sensors, &st, 2, &c);
  assert_int_equal(c.roll, -3002);
  sensors.gyro_dps[0] = 50.0; /* odd tick: the command is held */
  fw_controller_step(&p, &s, &sp, &sensors, &st, 3, &c);
  assert_int_equal(c.roll, -3002);
}

/* thrust == 0: outputs 0 and every PID reset, rate PIDs to 0 (docs/model/cf2-firmware.md 5.4, 6.1
 * step 5); the first attitude tick with thrust then has the -1250 D kick for 1 deg/s of gyro. */
static void test_zero_thrust_resets(void **state) {
  (void)state;
  fw_params p;
  fw_params_default(&p);
  fw_controller_state s;
  fw_controller_init(&p, &s);
  fw_setpoint sp = manual_setpoint(0.0);
  fw_state st;
  memset(&st, 0, sizeof st);
  st.attitude_deg[2] = 33.0;
  fw_sensor_data sensors = {{1.0, 0, 0}, {0, 0, 1}};
  fw_control c;
  for (uint64_t tick = 1; tick <= 9; tick++) {
    fw_controller_step(&p, &s, &sp, &sensors, &st, tick, &c);
    assert_int_equal(c.roll, 0);
    assert_int_equal(c.pitch, 0);
    assert_int_equal(c.yaw, 0);
    assert_near(s.attitude.rate[0].prev_measured, 0.0, 0);
    assert_near(s.attitude.rate[0].integ, 0.0, 0);
    assert_near(s.attitude_desired_deg[2], 33.0, 0);
  }
  sp.thrust = 30000.0;
  fw_controller_step(&p, &s, &sp, &sensors, &st, 10, &c);
  assert_near(s.attitude.rate[0].out_d, -1250.0, 1e-9);
  /* 250 (-1) + 500 (-1 x 0.002) - 1250 = -1501 */
  assert_int_equal(c.roll, -1501);
}

static void test_mode_change_reinit(void **state) {
  (void)state;
  fw_params p;
  fw_params_default(&p);
  fw_controller_state s;
  fw_controller_init(&p, &s);
  fw_setpoint sp = position_setpoint(0, 0, 1.0, 0);
  fw_state st;
  memset(&st, 0, sizeof st);
  st.position_m[0] = 0.3;
  st.position_m[2] = 0.5;
  st.attitude_deg[0] = 4.0;
  fw_sensor_data sensors = {{0, 0, 0}, {0, 0, 1}};
  fw_control c;
  for (uint64_t tick = 1; tick <= 20; tick++)
    fw_controller_step(&p, &s, &sp, &sensors, &st, tick, &c);
  assert_true(s.position.pos[2].integ > 0.0);
  assert_true(s.position.vel[2].integ > 0.0);
  /* switching z to velocity mode: position PIDs to the position, velocity PIDs to 0 */
  sp.mode.z = FW_MODE_VELOCITY;
  sp.velocity_ms[2] = 0.3;
  fw_controller_step(&p, &s, &sp, &sensors, &st, 21, &c);
  assert_near(s.position.pos[2].integ, 0.0, 0);
  assert_near(s.position.pos[0].prev_measured, 0.3, 0);
  assert_near(s.position.vel[2].integ, 0.0, 0);
  assert_near(s.attitude.angle[0].prev_measured, 4.0, 0);
  assert_near(s.attitude_desired_deg[0], 4.0, 0);
  /* the same modes again: no reset; tick 30's velocity step integrates 0.3 m/s x 0.01 s */
  for (uint64_t tick = 22; tick <= 30; tick++)
    fw_controller_step(&p, &s, &sp, &sensors, &st, tick, &c);
  assert_near(s.position.vel[2].integ, 0.003, 1e-15);
}

static void test_yaw_setpoint_modes(void **state) {
  (void)state;
  fw_params p;
  fw_params_default(&p);
  fw_controller_state s;
  fw_controller_init(&p, &s);
  fw_setpoint sp = manual_setpoint(30000.0);
  sp.attitude_rate_dps[2] = 50.0;
  fw_state st;
  memset(&st, 0, sizeof st);
  fw_sensor_data sensors = {{0, 0, 0}, {0, 0, 1}};
  fw_control c;
  for (uint64_t tick = 1; tick <= 20; tick++) /* 10 attitude ticks of 50 deg/s x 2 ms */
    fw_controller_step(&p, &s, &sp, &sensors, &st, tick, &c);
  assert_near(s.attitude_desired_deg[2], 1.0, 1e-12);
  /* wrapping past 180 */
  s.attitude_desired_deg[2] = 179.95;
  fw_controller_step(&p, &s, &sp, &sensors, &st, 22, &c);
  assert_near(s.attitude_desired_deg[2], -179.95, 1e-9);
  /* yaw_max_delta keeps it within 5 deg of the current yaw */
  p.controller.yaw_max_delta_deg = 5.0;
  s.attitude_desired_deg[2] = 4.99;
  fw_controller_step(&p, &s, &sp, &sensors, &st, 24, &c);
  assert_near(s.attitude_desired_deg[2], 5.0, 1e-12);
  /* absolute yaw, and the quaternion's yaw when yaw is disabled and quat is ABS */
  sp.mode.yaw = FW_MODE_ABS;
  sp.attitude_deg[2] = -45.0;
  fw_controller_step(&p, &s, &sp, &sensors, &st, 26, &c);
  assert_near(s.attitude_desired_deg[2], -45.0, 0);
  sp.mode.yaw = FW_MODE_DISABLE;
  sp.mode.quat = FW_MODE_ABS;
  const double half = 0.5 * 120.0 * 3.14159265358979323846 / 180.0;
  sp.quat_xyzw[2] = sin(half);
  sp.quat_xyzw[3] = cos(half);
  fw_controller_step(&p, &s, &sp, &sensors, &st, 28, &c);
  assert_near(s.attitude_desired_deg[2], 120.0, 1e-9);
}

static void test_rate_mode_overrides_but_angle_pid_integrates(void **state) {
  (void)state;
  fw_params p;
  fw_params_default(&p);
  fw_controller_state s;
  fw_controller_init(&p, &s);
  fw_setpoint sp = manual_setpoint(30000.0);
  sp.mode.roll = FW_MODE_VELOCITY;
  sp.attitude_rate_dps[0] = 20.0;
  sp.attitude_deg[0] = 10.0; /* ignored for the rate, but the angle PID still sees it */
  fw_state st;
  memset(&st, 0, sizeof st);
  fw_sensor_data sensors = {{0, 0, 0}, {0, 0, 1}};
  fw_control c;
  fw_controller_step(&p, &s, &sp, &sensors, &st, 1, &c);
  fw_controller_step(&p, &s, &sp, &sensors, &st, 2, &c);
  assert_near(s.rate_desired_dps[0], 20.0, 0);
  assert_near(s.attitude.angle[0].integ, 10.0 * 0.002, 1e-15);
  /* 250 x 20 + 500 x 0.04 = 5020 */
  assert_int_equal(c.roll, 5020);
}

/* The stabilizer: tick counter from 1, Mahony on every 4th tick before the controller, the
 * battery filter and compensation every tick. */
static void test_stabilizer_tick_order(void **state) {
  (void)state;
  fw_params p;
  fw_params_default(&p);
  p.plant.motor.pwm_bits = 0;
  fw_stabilizer_state s;
  assert_int_equal(fw_stabilizer_init(&p, &s), 0);
  assert_int_equal((int)s.tick, 1);
  fw_setpoint sp = manual_setpoint(38840.0);
  fw_stabilizer_input in;
  memset(&in, 0, sizeof in);
  in.sensors.acc_g[2] = 1.0;
  in.sensors.gyro_dps[0] = 25.0; /* rolling right */
  in.battery_v = 3.9;
  fw_stabilizer_output out;
  for (int i = 1; i <= 3; i++) {
    fw_stabilizer_step(&p, &s, &sp, &in, &out);
    assert_int_equal((int)out.tick, i);
    assert_near(out.state.attitude_deg[0], 0.0, 0); /* no estimate yet */
  }
  fw_stabilizer_step(&p, &s, &sp, &in, &out);
  assert_int_equal((int)out.tick, 4);
  /* one Mahony step of 25 deg/s x 4 ms = 0.1 deg, seen by this tick's attitude PID */
  assert_near(out.state.attitude_deg[0], 0.1, 1e-6);
  assert_near(s.controller.attitude.angle[0].error, -out.state.attitude_deg[0], 1e-15);
  /* battery: four ticks of the filter from 4.2 towards 3.9 */
  assert_near(s.battery_filtered_v, 3.9 + 0.3 * pow(0.99, 4), 1e-12);
  /* compensation of each mixed command with that voltage, then the cap */
  for (int i = 0; i < 4; i++) {
    assert_int_equal(out.motor_req[i], fw_motor_compensate(&p.plant.motor, out.motor_uncapped[i],
                                                           s.battery_filtered_v));
    assert_near(out.motor_duty[i], out.motor_ratio[i] / 65535.0, 0);
  }
  /* rolling right is opposed: M1/M2 (right side) raised */
  assert_true(out.motor_uncapped[0] > out.motor_uncapped[2]);
  /* a rate that does not divide the main loop is refused */
  p.controller.estimator_rate_hz = 300.0;
  assert_int_equal(fw_stabilizer_init(&p, &s), -1);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_velocity_error_pitch_demand),
      cmocka_unit_test(test_position_thrust_law),
      cmocka_unit_test(test_body_yaw_rotation),
      cmocka_unit_test(test_rate_gating),
      cmocka_unit_test(test_controller_holds_between_attitude_ticks),
      cmocka_unit_test(test_zero_thrust_resets),
      cmocka_unit_test(test_mode_change_reinit),
      cmocka_unit_test(test_yaw_setpoint_modes),
      cmocka_unit_test(test_rate_mode_overrides_but_angle_pid_integrates),
      cmocka_unit_test(test_stabilizer_tick_order),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
