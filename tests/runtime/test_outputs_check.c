/* cfs_task_check_outputs: a step's NaN, Inf or out-of-range output is named where it is made
 * (participant, task, tick, topic, vehicle, field) and every bad value is counted; valid
 * outputs and outputs a step did not write (NULL) pass. */
#include "runtime_test.h"

#include <math.h>

#include "cfs_participant.h"
#include "cfsim.h"

static cfs_participant physics_like(void) {
  cfs_participant p;
  memset(&p, 0, sizeof p);
  snprintf(p.name, sizeof p.name, "physics");
  snprintf(p.role, sizeof p.role, "physics");
  p.n_tasks = 1;
  p.tasks[0].name = "step";
  p.tasks[0].rate_hz = 240;
  p.tasks[0].n_out = 1;
  p.tasks[0].out[0] = (cfs_port){"state", "State", 1};
  return p;
}

static void test_valid_and_unwritten_outputs_pass(void **state) {
  (void)state;
  cfs_participant p = physics_like();
  cfsim_State s[2];
  memset(s, 0, sizeof s);
  s[0].quat_xyzw[3] = s[1].quat_xyzw[3] = 1.0;
  void *out[CFS_MAX_TASK_PORTS] = {s};
  char err[512] = "";
  assert_int_equal(cfs_task_check_outputs(&p, &p.tasks[0], out, 2, 5, err, sizeof err), 0);
  void *none[CFS_MAX_TASK_PORTS] = {NULL};
  assert_int_equal(cfs_task_check_outputs(&p, &p.tasks[0], none, 2, 5, err, sizeof err), 0);
}

static void test_nan_and_inf_are_named_and_counted(void **state) {
  (void)state;
  cfs_participant p = physics_like();
  cfsim_State s[2];
  memset(s, 0, sizeof s);
  s[0].quat_xyzw[3] = s[1].quat_xyzw[3] = 1.0;
  s[1].pos_m[2] = NAN;
  s[1].vel_ms[0] = INFINITY;
  s[1].quat_xyzw[0] = 2.0; /* out of its range */
  void *out[CFS_MAX_TASK_PORTS] = {s};
  char err[512] = "";
  assert_int_equal(cfs_task_check_outputs(&p, &p.tasks[0], out, 2, 1234, err, sizeof err), -1);
  assert_string_equal(err, "participant 'physics' (task step) produced 3 invalid values at tick "
                           "1234: topic 'state' vehicle 1: pos_m[2] = nan is not a finite number");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_valid_and_unwritten_outputs_pass),
      cmocka_unit_test(test_nan_and_inf_are_named_and_counted),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
