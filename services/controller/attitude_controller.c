#include "attitude_controller.h"

#include <stddef.h>

void attitude_controller_reset(attitude_controller_state *s) {
  for (int axis = 0; axis < 3; axis++) {
    paper_pid_reset(&s->attitude[axis]);
    paper_pid_reset(&s->rate[axis]);
  }
}

const double *attitude_controller_feedback(const controller_params *p, const double estimate_deg[3],
                                           const double truth_deg[3]) {
  return p->attitude_source == CONTROLLER_ATTITUDE_TRUTH ? truth_deg : estimate_deg;
}

void attitude_controller_update(const controller_params *p, attitude_controller_state *s,
                                const double attitude_des_deg[3], const double attitude_deg[3],
                                const double gyro_rads[3], double rate_des_dps[3],
                                double delta_pwm[3]) {
  const double dt_s = 1.0 / p->pid_rate_hz;
  for (int axis = 0; axis < 3; axis++) {
    const paper_pid_gains attitude_gains = {p->attitude_kp[axis], p->attitude_ki[axis],
                                            p->attitude_kd[axis], dt_s, p->i_clip};
    const paper_pid_gains rate_gains = {p->rate_kp[axis], p->rate_ki[axis], p->rate_kd[axis], dt_s,
                                        p->i_clip};
    const double rate_des = paper_pid_update(&attitude_gains, &s->attitude[axis],
                                             attitude_des_deg[axis], attitude_deg[axis]);
    /* deg/s set point against rad/s measurement: the paper's code does exactly this */
    delta_pwm[axis] = paper_pid_update(&rate_gains, &s->rate[axis], rate_des, gyro_rads[axis]);
    if (rate_des_dps != NULL) rate_des_dps[axis] = rate_des;
  }
}

void attitude_controller_rate_update(const controller_params *p, attitude_controller_state *s,
                                     const double rate_des[3], const double gyro_rads[3],
                                     double delta_pwm[3]) {
  const double dt_s = 1.0 / p->pid_rate_hz;
  for (int axis = 0; axis < 3; axis++) {
    const paper_pid_gains rate_gains = {p->rate_kp[axis], p->rate_ki[axis], p->rate_kd[axis], dt_s,
                                        p->i_clip};
    delta_pwm[axis] =
        paper_pid_update(&rate_gains, &s->rate[axis], rate_des[axis], gyro_rads[axis]);
  }
}
