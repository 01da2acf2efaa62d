/* fw_stabilizer: one 1 kHz tick of the firmware's stabilizer loop (docs/model/cf2-firmware.md
 * 1, 3.1, 7.2), in the firmware's order, with the step counter starting at 1:
 *   1. sensors: the latest filtered IMU sample (fw_imu) is the input
 *   2. estimator: Mahony on ticks divisible by main/estimator rate (every 4th), on the latest
 *      sample with the fixed dt 1/estimator_rate; attitude held in between. Position and
 *      velocity come from outside (truth, as a Kalman/mocap stand-in: the complementary
 *      estimator provides no x/y)
 *   3. controller (fw_controller)
 *   4. power distribution -> battery filter and compensation -> cap -> PWM duty
 *   5. tick++
 * The supervisor is not modelled: the cf2 auto-arms and the motors are always allowed. */
#ifndef FW_STABILIZER_H
#define FW_STABILIZER_H

#include <stdint.h>

#include "fw_controller.h"
#include "fw_mahony.h"
#include "fw_params.h"
#include "fw_types.h"

typedef struct {
  uint64_t tick; /* number of the next step, 1 before the first */
  fw_mahony_state mahony;
  fw_state state; /* the estimate the controller sees */
  fw_controller_state controller;
  double battery_filtered_v;
} fw_stabilizer_state;

typedef struct {
  fw_sensor_data sensors; /* the latest filtered IMU sample */
  double position_m[3];   /* external position estimate, world */
  double velocity_ms[3];  /* external velocity estimate, world */
  double battery_v;       /* measured battery voltage, V */
} fw_stabilizer_input;

typedef struct {
  uint64_t tick;  /* the step just run */
  fw_state state; /* estimate used */
  fw_control control;
  int32_t motor_uncapped[FW_MOTORS]; /* power distribution */
  int32_t motor_req[FW_MOTORS];      /* after battery compensation (motor.m1req..) */
  uint16_t motor_ratio[FW_MOTORS];   /* after the cap (motor.m1..) */
  double motor_duty[FW_MOTORS];      /* PWM duty cycle, 0..1 */
} fw_stabilizer_output;

/* 0, or -1 when a rate does not divide the main rate. */
int fw_stabilizer_init(const fw_params *p, fw_stabilizer_state *s);

void fw_stabilizer_step(const fw_params *p, fw_stabilizer_state *s, const fw_setpoint *sp,
                        const fw_stabilizer_input *in, fw_stabilizer_output *out);

#endif
