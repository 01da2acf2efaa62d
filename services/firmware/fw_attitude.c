#include "fw_attitude.h"

#include <math.h>

#define FW_INT16_LIMIT 32767.0

int16_t fw_saturate_int16(double v) {
  /* -32768 is excluded so that the yaw output can be negated */
  if (v > FW_INT16_LIMIT) return (int16_t)FW_INT16_LIMIT;
  if (v < -FW_INT16_LIMIT) return (int16_t)-FW_INT16_LIMIT;
  if (isnan(v)) return 0; /* the firmware leaves this undefined */
  return (int16_t)v;
}

void fw_attitude_init(const fw_controller_params *p, fw_attitude_state *s) {
  const double dt = 1.0 / p->attitude_rate_hz;
  for (int i = 0; i < 3; i++) {
    fw_pid_init(&s->angle[i], &p->attitude[i], dt);
    fw_pid_init(&s->rate[i], &p->rate[i], dt);
  }
}

void fw_attitude_reset(fw_attitude_state *s, const double attitude_deg[3]) {
  for (int i = 0; i < 3; i++) {
    fw_pid_reset(&s->angle[i], attitude_deg[i]);
    fw_pid_reset(&s->rate[i], 0.0);
  }
}

void fw_attitude_angle_update(const fw_controller_params *p, fw_attitude_state *s,
                              const double desired_deg[3], const double attitude_deg[3],
                              double rate_desired_dps[3]) {
  for (int i = 0; i < 3; i++)
    rate_desired_dps[i] =
        fw_pid_update(&p->attitude[i], &s->angle[i], desired_deg[i], attitude_deg[i], i == FW_YAW);
}

void fw_attitude_rate_update(const fw_controller_params *p, fw_attitude_state *s,
                             const double rate_desired_dps[3], const double gyro_dps[3],
                             fw_control *control) {
  /* the gyro's +y is nose down; the legacy pitch loop wants + = nose up */
  const double measured[3] = {gyro_dps[0], -gyro_dps[1], gyro_dps[2]};
  int16_t out[3];
  for (int i = 0; i < 3; i++)
    out[i] = fw_saturate_int16(
        fw_pid_update(&p->rate[i], &s->rate[i], rate_desired_dps[i], measured[i], false));
  control->roll = out[FW_ROLL];
  control->pitch = out[FW_PITCH];
  control->yaw = (int16_t)-out[FW_YAW];
}
