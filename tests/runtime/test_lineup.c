/* cfs_lineup_build: who takes part in a run (the object's services, the scenario's clients, the
 * recorder), "name:program args" client specs, and refused lineups. */
#include "runtime_test.h"

#include "cfs_run.h"
#include "cfs_scenario.h"

/* Parses yaml, loads the run parameters and builds the lineup; returns its result. */
static int build(const char *yaml, cfs_lineup *l, char *err, size_t errlen) {
  cfs_scenario sc;
  cfs_run_params run;
  memset(&sc, 0, sizeof sc);
  assert_int_equal(cfs_scenario_parse(&sc, yaml, strlen(yaml), "lineup.yaml", err, errlen), 0);
  assert_int_equal(cfs_run_params_load(&sc, &run, err, errlen), 0);
  int rc = cfs_lineup_build(&sc, &run, l, err, errlen);
  cfs_scenario_free(&sc);
  return rc;
}

static void assert_entry(const cfs_lineup *l, int i, const char *name, const char *role,
                         const char *program) {
  assert_true(i < l->n);
  assert_string_equal(l->e[i].name, name);
  assert_string_equal(l->e[i].role, role);
  assert_string_equal(l->e[i].program, program);
}

/* The default object is the whitebox: physics, controller, sensors, estimator, then the
 * clients, then the recorder. */
static void test_whitebox(void **state) {
  (void)state;
  cfs_lineup l;
  char err[256] = "";
  assert_int_equal(build("clients: [trajectory]\n", &l, err, sizeof err), 0);
  assert_int_equal(l.n, 6);
  assert_entry(&l, 0, "physics", "physics", "cfsim-physics");
  assert_entry(&l, 1, "controller", "controller", "cfsim-controller");
  assert_entry(&l, 2, "sensors", "sensors", "cfsim-sensors");
  assert_entry(&l, 3, "estimator", "estimator", "cfsim-estimator");
  assert_entry(&l, 4, "trajectory", "trajectory", "cfsim-trajectory");
  assert_entry(&l, 5, "recorder", "recorder", "cfsim-recorder");
}

static void test_ode_without_recorder(void **state) {
  (void)state;
  cfs_lineup l;
  char err[256] = "";
  assert_int_equal(
      build("object: ode\nclients: [trajectory]\nrun: {record: 0}\n", &l, err, sizeof err), 0);
  assert_int_equal(l.n, 2);
  assert_entry(&l, 0, "odemodel", "odemodel", "cfsim-odemodel");
  assert_entry(&l, 1, "trajectory", "trajectory", "cfsim-trajectory");
}

static long whc_for(const char *yaml, size_t largest, int open_run) {
  cfs_scenario sc;
  cfs_run_params run;
  char err[256] = "";
  memset(&sc, 0, sizeof sc);
  assert_int_equal(cfs_scenario_parse(&sc, yaml, strlen(yaml), "whc.yaml", err, sizeof err), 0);
  assert_int_equal(cfs_run_params_load(&sc, &run, err, sizeof err), 0);
  long bytes = cfs_run_whc_high_init(&run, largest, open_run);
  cfs_scenario_free(&sc);
  return bytes;
}

/* A writer's history mark: four windows (plus two periods) of every vehicle's largest sample
 * with its CDR header, at least 32 kB (4 MB open to other vendors); a paced run's window is at
 * least 128 periods. */
static void test_whc_high_init(void **state) {
  (void)state;
  assert_int_equal(whc_for("clients: [trajectory]\n", 144, 0), 32 * 1024);
  assert_int_equal(whc_for("run: {vehicles: 64}\n", 144, 0), 4L * (32 + 2) * 64 * 152);
  assert_int_equal(whc_for("run: {vehicles: 64, window: 128}\n", 144, 0),
                   4L * (128 + 2) * 64 * 152);
  assert_int_equal(whc_for("run: {vehicles: 4, realtime: 1}\n", 144, 0), 4L * (128 + 2) * 4 * 152);
  assert_int_equal(whc_for("run: {vehicles: 4, window: 200, realtime: 1}\n", 144, 0),
                   4L * (200 + 2) * 4 * 152);
  /* open to other vendors, whose readers may acknowledge late */
  assert_int_equal(whc_for("clients: [trajectory]\n", 144, 1), 4L * 1024 * 1024);
  assert_int_equal(whc_for("run: {vehicles: 64, window: 128}\n", 144, 1),
                   4L * (128 + 2) * 64 * 152);
}

/* "name:program args": the name is also the role; the program keeps its arguments. */
static void test_program_specs(void **state) {
  (void)state;
  cfs_lineup l;
  char err[256] = "";
  assert_int_equal(build("object: none\n"
                         "clients: [\"chain_a:cfsim-testchain\",\n"
                         "          \"chain_b:cfsim-testchain --type-hash 1234\",\n"
                         "          \"probe:/opt/tools/probe -v\"]\n",
                         &l, err, sizeof err),
                   0);
  assert_int_equal(l.n, 4);
  assert_entry(&l, 0, "chain_a", "chain_a", "cfsim-testchain");
  assert_entry(&l, 1, "chain_b", "chain_b", "cfsim-testchain --type-hash 1234");
  assert_entry(&l, 2, "probe", "probe", "/opt/tools/probe -v");
  assert_entry(&l, 3, "recorder", "recorder", "cfsim-recorder");
}

static void test_duplicate_names(void **state) {
  (void)state;
  cfs_lineup l;
  char err[256] = "";
  assert_int_equal(build("clients: [trajectory, trajectory]\n", &l, err, sizeof err), -1);
  assert_string_equal(err, "participant name 'trajectory' appears twice in the scenario");
  /* a client may not take the name of an object service or of the recorder either */
  assert_int_equal(build("clients: [\"physics:cfsim-testchain\"]\n", &l, err, sizeof err), -1);
  assert_string_equal(err, "participant name 'physics' appears twice in the scenario");
  assert_int_equal(build("object: none\nclients: [recorder]\n", &l, err, sizeof err), -1);
  assert_string_equal(err, "participant name 'recorder' appears twice in the scenario");
  /* without the recorder the same client list is fine */
  assert_int_equal(
      build("object: none\nclients: [recorder]\nrun: {record: 0}\n", &l, err, sizeof err), 0);
  assert_int_equal(l.n, 1);
}

static void test_malformed_specs(void **state) {
  (void)state;
  cfs_lineup l;
  char err[256] = "";
  assert_int_equal(build("object: none\nclients: [\"probe:\"]\n", &l, err, sizeof err), -1);
  assert_string_equal(err, "client 'probe:': empty program after ':'");
  assert_int_equal(build("object: none\nclients: [\":cfsim-testchain\"]\n", &l, err, sizeof err),
                   -1);
  assert_string_equal(err, "participant '': empty or too long name");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_whitebox),        cmocka_unit_test(test_ode_without_recorder),
      cmocka_unit_test(test_program_specs),   cmocka_unit_test(test_duplicate_names),
      cmocka_unit_test(test_malformed_specs), cmocka_unit_test(test_whc_high_init),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
