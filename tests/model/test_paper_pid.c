/* paper_pid: update sequence, derivative kick, I-term clip (docs/model/paper-2022.md 5.0). */
#include "model_test.h"

#include "paper_pid.h"

static void test_update_sequence_with_derivative_kick(void **state) {
  (void)state;
  const paper_pid_gains g = {2.0, 0.5, 0.1, 0.1, 5000.0};
  paper_pid_state s;
  paper_pid_reset(&s);
  /* e = 1, e_prev = 0: 2*1 + 0.5*1*0.1 + 0.1*(1 - 0)/0.1 = 2 + 0.05 + 1 */
  assert_near(paper_pid_update(&g, &s, 1.0, 0.0), 3.05, 1e-12);
  /* e = 1 again: no derivative, integral 0.1 */
  assert_near(paper_pid_update(&g, &s, 1.0, 0.0), 2.1, 1e-12);
  /* e = 0.5 (desired 1.5, current 1): 1 + 0.125 + 0.1*(-0.5)/0.1 */
  assert_near(paper_pid_update(&g, &s, 1.5, 1.0), 0.625, 1e-12);
  assert_near(s.integral, 0.125, 1e-12);
  assert_near(s.prev_error, 0.5, 0.0);
}

static void test_reset_brings_back_the_kick(void **state) {
  (void)state;
  const paper_pid_gains g = {0.0, 0.0, 1.0, 0.5, 5000.0};
  paper_pid_state s;
  paper_pid_reset(&s);
  assert_near(paper_pid_update(&g, &s, 3.0, 0.0), 6.0, 1e-12); /* kick: 3 / 0.5 */
  assert_near(paper_pid_update(&g, &s, 3.0, 0.0), 0.0, 1e-12);
  paper_pid_reset(&s);
  assert_near(paper_pid_update(&g, &s, 3.0, 0.0), 6.0, 1e-12);
}

static void test_i_clip_limits_the_term_not_the_accumulator(void **state) {
  (void)state;
  const paper_pid_gains g = {0.0, 100.0, 0.0, 1.0, 5000.0};
  paper_pid_state s;
  paper_pid_reset(&s);
  assert_near(paper_pid_update(&g, &s, 30.0, 0.0), 3000.0, 1e-9);
  assert_near(paper_pid_update(&g, &s, 30.0, 0.0), 5000.0, 1e-9); /* integral 6000, clipped */
  assert_near(s.integral, 6000.0, 1e-9);
  /* the accumulator winds down from 6000, so the output stays at the clip for one more call */
  assert_near(paper_pid_update(&g, &s, -10.0, 0.0), 5000.0, 1e-9);
  assert_near(paper_pid_update(&g, &s, -10.0, 0.0), 4000.0, 1e-9);
  assert_near(paper_pid_update(&g, &s, -200.0, 0.0), -5000.0, 1e-9); /* integral -16000 */
  assert_near(s.integral, -16000.0, 1e-9);
}

static void test_no_output_limit(void **state) {
  (void)state;
  /* the rate PID's first call in the line run gives dPWM of about -222 000: nothing clips it */
  const paper_pid_gains g = {250.0, 100.0, 12.5, 0.01, 5000.0};
  paper_pid_state s;
  paper_pid_reset(&s);
  assert_near(paper_pid_update(&g, &s, -148.0, 0.0), -148.0 * 1501.0, 1e-6);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_update_sequence_with_derivative_kick),
      cmocka_unit_test(test_reset_brings_back_the_kick),
      cmocka_unit_test(test_i_clip_limits_the_term_not_the_accumulator),
      cmocka_unit_test(test_no_output_limit),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
