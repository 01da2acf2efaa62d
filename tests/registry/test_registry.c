/* The service registry (services/runtime/cfs_service_registry.h) and what is derived from it:
 * - every table a service's create reads, under every profile and the variants the built-in
 *   scenarios use, is in its registry line (else the gateway would not send it to a device,
 *   and a device would run that table's defaults: the wrapper below records every
 *   cfs_scenario_apply);
 * - the list of every table (cfs_registry_tables) holds each service's tables once, in the
 *   order logs have always had them;
 * - each replaceable service has its run.replace.<role> key, each object's lineup is its
 *   services in registry order. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "cfs_registry.h"
#include "cfs_run.h"
#include "cfs_scenario.h"
#include "cfs_services.h"

/* ---- which tables a create reads -------------------------------------------------------- */

#define MAX_APPLIED 64
static const cfs_param_table *applied[MAX_APPLIED];
static int n_applied;

int __real_cfs_scenario_apply(const cfs_scenario *sc, const cfs_param_table *t, void *params,
                              char *err, size_t errlen);
int __wrap_cfs_scenario_apply(const cfs_scenario *sc, const cfs_param_table *t, void *params,
                              char *err, size_t errlen);
int __wrap_cfs_scenario_apply(const cfs_scenario *sc, const cfs_param_table *t, void *params,
                              char *err, size_t errlen) {
  if (n_applied < MAX_APPLIED) applied[n_applied++] = t;
  return __real_cfs_scenario_apply(sc, t, params, err, errlen);
}

static int lists_table(const cfs_service *svc, const cfs_param_table *t) {
  for (size_t k = 0; k < svc->n_tables; k++)
    if (svc->tables[k] == t) return 1;
  return 0;
}

/* created[service][profile]: some variant built that service under that profile */
static int created[16][2];

static void create_lineup(const char *scenario, const char *const *sets) {
  cfs_scenario sc;
  cfs_run_params run;
  cfs_lineup lineup;
  char err[1024];
  if (cfs_scenario_load(&sc, scenario, err, sizeof err) != 0) fail_msg("%s: %s", scenario, err);
  for (int i = 0; sets && sets[i]; i++)
    if (cfs_scenario_set(&sc, sets[i], err, sizeof err) != 0) fail_msg("%s: %s", scenario, err);
  if (cfs_run_params_load(&sc, &run, err, sizeof err) != 0 ||
      cfs_lineup_build(&sc, &run, &lineup, err, sizeof err) != 0)
    fail_msg("%s: %s", scenario, err);
  size_t n_services;
  const cfs_service *const *services = cfs_services_all(&n_services);
  assert_true(n_services <= 16);
  for (int i = 0; i < lineup.n; i++) {
    const cfs_service *svc = cfs_service_find(lineup.e[i].role);
    if (!svc) continue; /* the recorder, a test program */
    cfs_participant p;
    memset(&p, 0, sizeof p);
    snprintf(p.name, sizeof p.name, "%s", lineup.e[i].name);
    snprintf(p.role, sizeof p.role, "%s", lineup.e[i].role);
    n_applied = 0;
    if (svc->create(&p, &sc, &run, err, sizeof err) != 0)
      fail_msg("%s: %s: %s", scenario, svc->role, err);
    assert_true(n_applied < MAX_APPLIED);
    for (int k = 0; k < n_applied; k++)
      if (!lists_table(svc, applied[k]))
        fail_msg("%s (profile %d): the %s service reads table '%s', which its line in "
                 "cfs_service_registry.h does not list",
                 scenario, run.profile, svc->role, applied[k]->section);
    for (size_t s = 0; s < n_services; s++)
      if (services[s] == svc) created[s][run.profile] = 1;
    cfs_participant_destroy(&p);
  }
  cfs_scenario_free(&sc);
}

static void every_table_a_service_reads_is_listed(void **state) {
  (void)state;
  static const char *const ode[] = {"object=ode", NULL};
  static const char *const truth[] = {"controller.attitude_source=truth", NULL};
  static const char *const fw_ode[] = {"object=ode", "profile=cf2firmware", NULL};
  static const char *const fw_paper_client[] = {"trajectory.client=paper", NULL};
  create_lineup("paper/line", NULL);
  create_lineup("paper/line", ode);
  create_lineup("paper/line", truth);
  create_lineup("paper/line", fw_ode);
  create_lineup("firmware/hover", NULL);
  create_lineup("firmware/hover", fw_paper_client);
  static const char *const paper_profile[] = {"profile=paper2022", NULL};
  create_lineup("firmware/mocap", NULL); /* the motion-capture client, both profiles */
  create_lineup("firmware/mocap", paper_profile);
  size_t n;
  const cfs_service *const *services = cfs_services_all(&n);
  for (size_t s = 0; s < n; s++)
    for (int profile = 0; profile < 2; profile++)
      if (!created[s][profile])
        fail_msg("no variant built the %s service under profile %d", services[s]->role, profile);
}

/* ---- the list of every table ------------------------------------------------------------ */

static void every_table_once_in_log_order(void **state) {
  (void)state;
  size_t n, n_services;
  const cfs_param_table *const *t = cfs_registry_tables(&n);
  const cfs_service *const *services = cfs_services_all(&n_services);
  for (size_t i = 0; i < n; i++)
    for (size_t j = i + 1; j < n; j++)
      if (t[i] == t[j] || strcmp(t[i]->section, t[j]->section) == 0)
        fail_msg("table '%s' appears twice", t[i]->section);
  for (size_t s = 0; s < n_services; s++)
    for (size_t k = 0; k < services[s]->n_tables; k++) {
      int found = 0;
      for (size_t i = 0; i < n; i++)
        found |= t[i] == services[s]->tables[k];
      if (!found)
        fail_msg("table '%s' of the %s service is not in cfs_registry_tables",
                 services[s]->tables[k]->section, services[s]->role);
    }
  /* the header of every log made so far has its parameters in this table order */
  static const char *const log_order[] = {
      "run",        "physics",     "controller",    "sensors",       "estimator",
      "trajectory", "ode",         "test",          "fw_controller", "fw_sensors",
      "fw_motor",   "fw_position", "fw_trajectory", "crtp",          "fw_mahony"};
  assert_true(n >= sizeof log_order / sizeof log_order[0]);
  for (size_t i = 0; i < sizeof log_order / sizeof log_order[0]; i++)
    assert_string_equal(t[i]->section, log_order[i]);
}

/* ---- run.replace.<role> and the lineups ------------------------------------------------- */

static void replace_keys_and_lineups(void **state) {
  (void)state;
  size_t n;
  const cfs_service *const *services = cfs_services_all(&n);
  int n_replaceable = 0;
  for (int r = 0; cfs_run_replaceable_roles[r]; r++, n_replaceable++) {
    char key[64];
    snprintf(key, sizeof key, "run.replace.%s", cfs_run_replaceable_roles[r]);
    assert_non_null(cfs_params_find(&cfs_run_param_table, key));
    assert_non_null(cfs_service_find(cfs_run_replaceable_roles[r]));
  }
  assert_int_equal(n_replaceable, CFS_RUN_N_REPLACEABLE);
  assert_true(n_replaceable >= 6);
  /* the white-box lineup is the white-box services in registry order: physics first, the
   * order every log's participant list has */
  const char *roles[CFS_MAX_LINEUP];
  int n_whitebox = cfs_object_roles(CFS_OBJECT_WHITEBOX, roles, CFS_MAX_LINEUP);
  assert_int_equal(n_whitebox, 4);
  static const char *const whitebox[] = {"physics", "controller", "sensors", "estimator"};
  for (int i = 0; i < n_whitebox; i++)
    assert_string_equal(roles[i], whitebox[i]);
  assert_int_equal(cfs_object_roles(CFS_OBJECT_ODE, roles, CFS_MAX_LINEUP), 1);
  assert_string_equal(roles[0], "odemodel");
  assert_int_equal(cfs_object_roles(CFS_OBJECT_CRAZYFLIE, roles, CFS_MAX_LINEUP), 0);
  assert_int_equal(cfs_object_roles(CFS_OBJECT_NONE, roles, CFS_MAX_LINEUP), 0);
  /* a role in two lists would be two participants of one name */
  for (size_t i = 0; i < n; i++)
    for (size_t j = i + 1; j < n; j++)
      assert_string_not_equal(services[i]->role, services[j]->role);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(every_table_a_service_reads_is_listed),
      cmocka_unit_test(every_table_once_in_log_order),
      cmocka_unit_test(replace_keys_and_lineups),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
