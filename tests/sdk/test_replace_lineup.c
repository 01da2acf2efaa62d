/* run.replace.<role>: the lineup entry of that role runs the user's program under the same name
 * and role; bad replacements are refused with the key named; the key stays out of the log. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "cfs_run.h"
#include "cfs_scenario.h"

/* The lineup of paper-like yaml with --set style assignments; returns cfs_lineup_build's. */
static int build(const char *yaml, const char *const *sets, cfs_lineup *l, char *err,
                 size_t errlen) {
  cfs_scenario sc;
  cfs_run_params run;
  memset(&sc, 0, sizeof sc);
  assert_int_equal(cfs_scenario_parse(&sc, yaml, strlen(yaml), "replace.yaml", err, errlen), 0);
  for (int i = 0; sets && sets[i]; i++)
    assert_int_equal(cfs_scenario_set(&sc, sets[i], err, errlen), 0);
  int rc = cfs_run_params_load(&sc, &run, err, errlen);
  if (rc == 0) rc = cfs_lineup_build(&sc, &run, l, err, errlen);
  cfs_scenario_free(&sc);
  return rc;
}

static void test_replaced_keeps_name_and_role(void **state) {
  (void)state;
  cfs_lineup l;
  char err[256] = "";
  const char *sets[] = {"run.replace.controller=/opt/me/my-controller",
                        "run.replace.trajectory=planner", NULL};
  assert_int_equal(build("clients: [trajectory]\n", sets, &l, err, sizeof err), 0);
  assert_int_equal(l.n, 6);
  assert_string_equal(l.e[1].name, "controller");
  assert_string_equal(l.e[1].role, "controller");
  assert_string_equal(l.e[1].program, "/opt/me/my-controller");
  assert_string_equal(l.e[4].name, "trajectory");
  assert_string_equal(l.e[4].program, "planner");
  /* the others are untouched */
  assert_string_equal(l.e[0].program, "cfsim-physics");
  assert_string_equal(l.e[5].program, "cfsim-recorder");
}

static void test_replace_in_scenario_file(void **state) {
  (void)state;
  cfs_lineup l;
  char err[256] = "";
  assert_int_equal(build("run:\n  replace:\n    estimator: ./est\n", NULL, &l, err, sizeof err), 0);
  assert_string_equal(l.e[3].role, "estimator");
  assert_string_equal(l.e[3].program, "./est");
  /* nothing of "cfsim-estimator" past the new text (the fused runner compares from byte 6) */
  for (size_t i = strlen("./est"); i < sizeof l.e[3].program; i++)
    assert_int_equal(l.e[3].program[i], 0);
}

static void test_refused(void **state) {
  (void)state;
  static const struct {
    const char *yaml, *set[3], *reason;
  } bad[] = {
      {"object: ode\n",
       {"run.replace.controller=/x/c"},
       "run.replace.controller = '/x/c': no "
       "service of that role in this run"},
      {"", {"run.replace.physics=/x/my physics"}, "must not hold spaces"},
      {"",
       {"run.replace.controller=/x/c", "run.gateway_for=controller"},
       "run.replace.controller and run.gateway_for = 'controller' both replace it"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    cfs_lineup l;
    char err[256] = "";
    const char *sets[3] = {bad[i].set[0], bad[i].set[1], NULL};
    assert_int_equal(build(bad[i].yaml, sets, &l, err, sizeof err), -1);
    if (!strstr(err, bad[i].reason)) fail_msg("case %zu: '%s'", i, err);
  }
}

static void test_not_in_log(void **state) {
  (void)state;
  for (int r = 0; cfs_run_replaceable_roles[r]; r++) {
    char key[64];
    snprintf(key, sizeof key, "run.replace.%s", cfs_run_replaceable_roles[r]);
    assert_int_equal(cfs_run_param_affects_results(key), 0);
  }
  assert_int_equal(cfs_run_param_affects_results("run.seed"), 1);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_replaced_keeps_name_and_role),
      cmocka_unit_test(test_replace_in_scenario_file),
      cmocka_unit_test(test_refused),
      cmocka_unit_test(test_not_in_log),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
