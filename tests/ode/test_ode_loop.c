/* The paper's ODE validation run of the line trajectory in one process: the 48 Hz trajectory
 * PID (clients/trajectory) driving the 50 Hz Kooi ODE with the EAGERx timing of
 * docs/model/paper-2022.md section 4, compared row by row with the ode_* columns of
 * reference/reference-line-paper2022.csv. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>

#include "kooi_ode.h"
#include "paper_stats.h"
#include "trajectory.h"

#define REFERENCE_CSV CFSIM_REFERENCE_DIR "/reference-line-paper2022.csv"
#define LINE_ROWS 1701 /* Table IV: max_steps 1700 */
/* row m = 1..LINE_ROWS holds ODE state floor(5 m / 24); the last one is state 354 */
#define LINE_STATES (5 * LINE_ROWS / 24 + 1)
#define LINE_COMMANDS (48 * LINE_STATES / 50 + 1)

typedef struct {
  kooi_ode_state states[LINE_STATES];         /* s_n after n ODE ticks */
  trajectory_command commands[LINE_COMMANDS]; /* output of trajectory tick i */
  long n_commands;
} line_run;

/* Runs ODE ticks 0 .. LINE_STATES - 2. ODE tick n integrates with trajectory output
 * floor(48 n / 50); trajectory tick i reads the ODE position of state floor(50 i / 48), which
 * is never later than the ODE tick that first needs it, so computing commands on demand is
 * causal. */
static void run_line(line_run *run) {
  kooi_ode_params ode;
  kooi_ode_params_default(&ode);
  trajectory_params traj;
  trajectory_params_default(&traj);
  traj.shape = TRAJECTORY_LINE;
  traj.pitch_sign = -1; /* the ODE object gets theta_c = -pitch */
  trajectory_state traj_state;
  trajectory_reset(&traj_state);

  double start[3];
  trajectory_start_position(TRAJECTORY_LINE, start);
  kooi_ode_init_state(start, &run->states[0]);
  run->n_commands = 0;

  for (long n = 0; n + 1 < LINE_STATES; n++) {
    const long i = 48 * n / 50;
    while (run->n_commands <= i) {
      const long k = run->n_commands;
      const long state_index = 50 * k / 48;
      assert_true(state_index <= n);
      kooi_ode_output pose;
      kooi_ode_export(&run->states[state_index], &pose);
      trajectory_step(&traj, &traj_state, pose.pos_m, &run->commands[k]);
      run->n_commands++;
    }
    const trajectory_command *cmd = &run->commands[i];
    const kooi_ode_input input = {cmd->thrust_pwm, cmd->attitude_deg[0], cmd->attitude_deg[1]};
    run->states[n + 1] = run->states[n];
    kooi_ode_step(&ode, &run->states[n + 1], &input);
  }
}

static line_run the_run; /* 355 states: too large to want on the stack */

static void test_first_trajectory_command_is_the_startup_quirk(void **unused) {
  (void)unused;
  run_line(&the_run);
  const trajectory_command *first = &the_run.commands[0];
  /* docs/model/paper-2022.md 5.1: Fz = -19.135 N, Fx = -8.790 N, pitch -24.67 deg, pwm 14000 */
  assert_true(fabs(first->force_z_n - -19.135132) < 1e-5);
  assert_true(fabs(first->force_x_n - -8.790006) < 1e-5);
  assert_true(fabs(first->pitch_deg - -24.67) < 0.005);
  assert_true(first->thrust_pwm == 14000.0);
  assert_true(fabs(first->attitude_deg[1] - 24.67) < 0.005); /* sent to the ODE as +theta_c */
}

static void test_line_run_matches_reference_every_row(void **unused) {
  (void)unused;
  run_line(&the_run);
  char err[256];
  paper_stats_run ref;
  if (paper_stats_run_load(REFERENCE_CSV, &ref, err, sizeof err) != 0) fail_msg("%s", err);
  assert_int_equal(ref.n_rows, LINE_ROWS);

  double max_dx = 0.0, max_dz = 0.0, max_dpitch = 0.0, max_abs_pitch = 0.0;
  for (long m = 1; m <= LINE_ROWS; m++) {
    kooi_ode_output out;
    kooi_ode_export(&the_run.states[5 * m / 24], &out);
    const size_t r = (size_t)(m - 1);
    assert_true(fabs(ref.time_s[r] - m / 240.0) < 1e-8);
    const double dx = fabs(out.pos_m[0] - ref.ode[PAPER_STATS_X][r]);
    const double dz = fabs(out.pos_m[2] - ref.ode[PAPER_STATS_Z][r]);
    const double dpitch = fabs(out.euler_deg[1] - ref.ode[PAPER_STATS_PITCH][r]);
    if (dx > 1e-4 || dz > 1e-4 || dpitch > 0.01) {
      paper_stats_run_free(&ref);
      fail_msg("row %ld: dx %g m, dz %g m, dpitch %g deg", m, dx, dz, dpitch);
    }
    max_dx = fmax(max_dx, dx);
    max_dz = fmax(max_dz, dz);
    max_dpitch = fmax(max_dpitch, dpitch);
    max_abs_pitch = fmax(max_abs_pitch, fabs(out.euler_deg[1]));
  }
  printf("ODE loop vs reference over %d rows: max |dx| %.3g m, |dz| %.3g m, |dpitch| %.3g deg\n",
         LINE_ROWS, max_dx, max_dz, max_dpitch);
  paper_stats_run_free(&ref);

  /* the paper: "the maximum pitch in the ODE model for the line trajectory is 31.93 deg" */
  char text[16];
  snprintf(text, sizeof text, "%.2f", max_abs_pitch);
  assert_string_equal(text, "31.93");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_first_trajectory_command_is_the_startup_quirk),
      cmocka_unit_test(test_line_run_matches_reference_every_row),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
