/* fw_controller: controllerPid, the firmware's cascaded PID controller, called every 1 kHz tick
 * (docs/model/cf2-firmware.md 6.1):
 *   0. setpoint modes changed since the last call (all DISABLE before the first) -> reinit:
 *      position PIDs to the position, velocity and rate PIDs to 0, attitude PIDs to the angles,
 *      D filters reset, desired roll/pitch = current roll/pitch
 *   1. attitude tick: desired yaw from the yaw rate (integrated, optionally kept within
 *      yaw_max_delta), the absolute yaw, or the setpoint quaternion's yaw; wrapped to +-180
 *   2. position tick: fw_position always runs, writing thrust and desired roll/pitch
 *   3. attitude tick: manual thrust if z is DISABLE, manual roll/pitch if x or y is DISABLE;
 *      angle PIDs (they always run), VELOCITY roll/pitch take the setpoint rates; rate PIDs
 *   4. every tick: control.thrust = the held thrust command
 *   5. thrust == 0: roll/pitch/yaw = 0, reinit, desired yaw = current yaw.
 * The control's roll/pitch/yaw change only on attitude ticks and are held in between. */
#ifndef FW_CONTROLLER_H
#define FW_CONTROLLER_H

#include <stdbool.h>
#include <stdint.h>

#include "fw_attitude.h"
#include "fw_params.h"
#include "fw_position.h"
#include "fw_types.h"

typedef struct {
  fw_attitude_state attitude;
  fw_position_state position;
  double attitude_desired_deg[3];  /* roll, legacy pitch, yaw setpoints of the angle PIDs */
  double rate_desired_dps[3];      /* setpoints of the rate PIDs */
  double actuator_thrust;          /* held thrust command, 0..65535 */
  fw_position_output position_out; /* the last position/velocity step, for logs */
  fw_setpoint_modes last_modes;
  fw_control control; /* held between attitude ticks */
} fw_controller_state;

/* RATE_DO_EXECUTE: a task at rate_hz runs on ticks divisible by main_rate_hz / rate_hz. */
bool fw_rate_due(double main_rate_hz, double rate_hz, uint64_t tick);

/* 0 when main_rate_hz is a positive integer multiple of rate_hz, else -1. */
int fw_rate_check(double main_rate_hz, double rate_hz);

void fw_controller_init(const fw_params *p, fw_controller_state *s);

/* One tick (the stabilizer's step counter, from 1). */
void fw_controller_step(const fw_params *p, fw_controller_state *s, const fw_setpoint *sp,
                        const fw_sensor_data *sensors, const fw_state *state, uint64_t tick,
                        fw_control *out);

#endif
