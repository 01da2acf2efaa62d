/* paper_pid: the generic discrete PID every loop of the paper's code uses
 * (docs/model/paper-2022.md 5.0).
 *
 *   e      = desired - current
 *   integ += ki e dt                 (the accumulator itself is not limited)
 *   u      = kp e + clip(integ, -i_clip, +i_clip) + kd (e - e_prev) / dt
 *   e_prev = e                       (starts at 0, so the first call has a derivative kick)
 * No output limit. */
#ifndef PAPER_PID_H
#define PAPER_PID_H

typedef struct {
  double kp, ki, kd;
  double dt_s;   /* 1 / rate */
  double i_clip; /* limit on the integral term's contribution (output units) */
} paper_pid_gains;

typedef struct {
  double integral;   /* sum of ki e dt, unclipped */
  double prev_error; /* e of the previous call, 0 after reset */
} paper_pid_state;

void paper_pid_reset(paper_pid_state *s);

double paper_pid_update(const paper_pid_gains *g, paper_pid_state *s, double desired,
                        double current);

#endif
