#include "paper_pid.h"

void paper_pid_reset(paper_pid_state *s) {
  s->integral = 0.0;
  s->prev_error = 0.0;
}

double paper_pid_update(const paper_pid_gains *g, paper_pid_state *s, double desired,
                        double current) {
  const double error = desired - current;
  s->integral += g->ki * error * g->dt_s;
  double i_term = s->integral;
  if (i_term > g->i_clip) i_term = g->i_clip;
  if (i_term < -g->i_clip) i_term = -g->i_clip;
  const double u = g->kp * error + i_term + g->kd * (error - s->prev_error) / g->dt_s;
  s->prev_error = error;
  return u;
}
