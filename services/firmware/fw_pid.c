#include "fw_pid.h"

#include <math.h>
#include <string.h>

static double clamp_symmetric(double v, double limit) {
  if (v > limit) return limit;
  if (v < -limit) return -limit;
  return v;
}

double fw_pid_wrap_once_deg(double a) {
  if (a > 180.0) return a - 360.0;
  if (a < -180.0) return a + 360.0;
  return a;
}

void fw_pid_reset_filter(fw_pid_state *s, const fw_pid_gains *g) {
  s->d_filter_active = 0;
  fw_lpf2p_clear(&s->d_filter);
  if (g->d_filter_enable && s->dt_s > 0.0 &&
      fw_lpf2p_design(1.0 / s->dt_s, g->d_filter_cutoff_hz, &s->d_coeffs) == 0)
    s->d_filter_active = 1;
}

void fw_pid_init(fw_pid_state *s, const fw_pid_gains *g, double dt_s) {
  memset(s, 0, sizeof *s);
  s->dt_s = dt_s;
  fw_pid_reset_filter(s, g);
}

void fw_pid_reset(fw_pid_state *s, double actual) {
  s->error = 0.0;
  s->integ = 0.0;
  s->deriv = 0.0;
  s->prev_measured = actual;
}

double fw_pid_update(const fw_pid_gains *g, fw_pid_state *s, double desired, double measured,
                     bool is_yaw_angle) {
  s->desired = desired;
  s->error = desired - measured;
  if (is_yaw_angle) s->error = fw_pid_wrap_once_deg(s->error);
  s->out_p = g->kp * s->error;

  double delta = -(measured - s->prev_measured);
  if (is_yaw_angle) delta = fw_pid_wrap_once_deg(delta);
  s->deriv = delta / s->dt_s;
  if (s->d_filter_active) s->deriv = fw_lpf2p_apply(&s->d_coeffs, &s->d_filter, s->deriv);
  if (isnan(s->deriv)) s->deriv = 0.0;
  s->out_d = g->kd * s->deriv;

  s->integ += s->error * s->dt_s;
  if (g->i_limit != 0.0) s->integ = clamp_symmetric(s->integ, g->i_limit);
  s->out_i = g->ki * s->integ;

  s->out_ff = g->kff * desired;

  double output = s->out_p + s->out_d + s->out_i + s->out_ff;
  if (g->output_limit != 0.0) output = clamp_symmetric(output, g->output_limit);
  s->prev_measured = measured;
  return output;
}
