/* The reference for tests/crtp/step_response.py: the cf2firmware model closed in one process (the
 * plant, the IMU, fw_stabilizer: the chain the lockstep firmware run steps, with the defaults of
 * firmware/hover), hovering at (0, 0, 0.5), given a 10 deg roll step after 0.5 s as
 *   legacy    the legacy RPYT setpoint decodes (roll ABS, yaw rate 0, z DISABLE, thrust THRUST)
 *   zdistance the generic z-distance setpoint decodes (roll ABS, yaw rate 0, z ABS 0.5 m)
 * Prints the estimated roll (stabilizer.roll) every 10 ms from the step on, 1 s: "t_s roll_deg". */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fw_imu.h"
#include "fw_params.h"
#include "fw_plant.h"
#include "fw_stabilizer.h"

#define STEP_AT_S 0.5
#define STEP_DEG 10.0
#define THRUST 38000.0

int main(int argc, char **argv) {
  if (argc != 2 || (strcmp(argv[1], "legacy") != 0 && strcmp(argv[1], "zdistance") != 0)) {
    fprintf(stderr, "usage: fw_step_reference legacy|zdistance\n");
    return 2;
  }
  const int legacy = strcmp(argv[1], "legacy") == 0;
  fw_params p;
  fw_params_default(&p);
  const double start[1][3] = {{0.0, 0.0, 0.5}}, yaw0 = 0.0;
  fw_plant_data *plant = fw_plant_create(&p.plant, 1, start, &yaw0);
  fw_imu_state imu;
  fw_stabilizer_state stab;
  if (!plant || fw_imu_init(&p.sensors, &imu) != 0 || fw_stabilizer_init(&p, &stab) != 0) {
    fprintf(stderr, "fw_step_reference: cannot build the model\n");
    if (plant) fw_plant_destroy(plant);
    return 1;
  }
  const double dt = 1.0 / p.controller.main_rate_hz;
  const long ticks = lround((STEP_AT_S + 1.0) / dt);
  int rc = 0;
  for (long k = 1; k <= ticks; k++) {
    const double t = (double)(k - 1) * dt;
    fw_setpoint sp;
    memset(&sp, 0, sizeof sp);
    sp.quat_xyzw[3] = 1.0;
    sp.mode.roll = sp.mode.pitch = FW_MODE_ABS;
    sp.mode.yaw = FW_MODE_VELOCITY;
    sp.attitude_deg[0] = t >= STEP_AT_S ? STEP_DEG : 0.0;
    if (legacy) {
      sp.thrust = THRUST;
    } else {
      sp.mode.z = FW_MODE_ABS;
      sp.position_m[2] = 0.5;
    }
    fw_plant_truth truth;
    fw_imu_sample sample;
    fw_stabilizer_input in;
    fw_stabilizer_output out;
    if (fw_plant_truth_get(plant, 0, &truth) != 0) {
      rc = 1;
      break;
    }
    fw_imu_step(&p.sensors, &imu, 0, (uint64_t)k, &truth.imu, &sample);
    in.sensors = sample.filtered;
    memcpy(in.position_m, truth.position_m, sizeof in.position_m);
    memcpy(in.velocity_ms, truth.velocity_ms, sizeof in.velocity_ms);
    in.battery_v = p.plant.motor.battery_v;
    fw_stabilizer_step(&p, &stab, &sp, &in, &out);
    const double duty[1][FW_MOTORS] = {
        {out.motor_duty[0], out.motor_duty[1], out.motor_duty[2], out.motor_duty[3]}};
    if (fw_plant_step(&p.plant, plant, duty) != 0) {
      rc = 1;
      break;
    }
    const long since = k - 1 - lround(STEP_AT_S / dt);
    if (since >= 0 && since % 10 == 0) printf("%.3f %.4f\n", since * dt, out.state.attitude_deg[0]);
  }
  fw_plant_destroy(plant);
  return rc;
}
