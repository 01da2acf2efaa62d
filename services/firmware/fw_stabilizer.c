#include "fw_stabilizer.h"

#include <string.h>

#include "fw_mixer.h"
#include "fw_motor.h"

int fw_stabilizer_init(const fw_params *p, fw_stabilizer_state *s) {
  const fw_controller_params *cp = &p->controller;
  if (fw_rate_check(cp->main_rate_hz, cp->attitude_rate_hz) != 0 ||
      fw_rate_check(cp->main_rate_hz, cp->estimator_rate_hz) != 0 ||
      fw_rate_check(cp->main_rate_hz, p->position.rate_hz) != 0)
    return -1;
  memset(s, 0, sizeof *s);
  s->tick = 1;
  fw_mahony_reset(&s->mahony);
  fw_mahony_quat_xyzw(&s->mahony, s->state.quat_xyzw);
  fw_controller_init(p, &s->controller);
  s->battery_filtered_v = p->plant.motor.battery_filter_init_v;
  return 0;
}

void fw_stabilizer_step(const fw_params *p, fw_stabilizer_state *s, const fw_setpoint *sp,
                        const fw_stabilizer_input *in, fw_stabilizer_output *out) {
  const fw_controller_params *cp = &p->controller;
  const fw_motor_params *mp = &p->plant.motor;
  const uint64_t tick = s->tick;

  if (fw_rate_due(cp->main_rate_hz, cp->estimator_rate_hz, tick)) {
    fw_mahony_update(&cp->mahony, &s->mahony, in->sensors.gyro_dps, in->sensors.acc_g,
                     1.0 / cp->estimator_rate_hz);
    fw_mahony_attitude_deg(&s->mahony, s->state.attitude_deg);
    fw_mahony_quat_xyzw(&s->mahony, s->state.quat_xyzw);
  }
  memcpy(s->state.position_m, in->position_m, sizeof s->state.position_m);
  memcpy(s->state.velocity_ms, in->velocity_ms, sizeof s->state.velocity_ms);

  fw_controller_step(p, &s->controller, sp, &in->sensors, &s->state, tick, &out->control);

  fw_mixer_distribute(&out->control, out->motor_uncapped);
  s->battery_filtered_v = fw_battery_filter_step(mp, s->battery_filtered_v, in->battery_v);
  for (int i = 0; i < FW_MOTORS; i++)
    out->motor_req[i] = fw_motor_compensate(mp, out->motor_uncapped[i], s->battery_filtered_v);
  fw_mixer_cap(&cp->mixer, out->motor_req, out->motor_ratio);
  for (int i = 0; i < FW_MOTORS; i++)
    out->motor_duty[i] = fw_motor_duty(mp, out->motor_ratio[i]);

  out->tick = tick;
  out->state = s->state;
  s->tick++;
}
