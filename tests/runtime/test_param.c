/* cfs_param: defaults, set/format round trips and error messages for every parameter type; the
 * run table (cfs_run): defaults, which keys affect results, loading and its checks. */
#include "runtime_test.h"

#include <float.h>
#include <limits.h>

#include "cfs_param.h"
#include "cfs_run.h"
#include "cfs_scenario.h"

typedef struct {
  double mass_kg;
  long rate_hz;
  int mode;
  char label[CFS_PARAM_STRLEN];
  double gain;
  long taps;
} demo_params;

static const char *const mode_choices[] = {"off", "rate", "attitude", NULL};

static const cfs_param_def demo_defs[] = {
    /* the widest ranges: every finite double, every long */
    CFS_PARAM_D(demo_params, mass_kg, "demo.mass", 0.027, (-DBL_MAX, DBL_MAX), "mass, kg"),
    CFS_PARAM_I(demo_params, rate_hz, "demo.rate_hz", 100, (LONG_MIN, LONG_MAX), "loop rate, Hz"),
    CFS_PARAM_E(demo_params, mode, "demo.mode", 2, mode_choices, "control mode"),
    CFS_PARAM_S(demo_params, label, "demo.label", "cf2", "vehicle label"),
    /* ranges with an open bound */
    CFS_PARAM_D(demo_params, gain, "demo.gain", 1, (0, 10, CFS_PARAM_MIN_OPEN), "loop gain, 1"),
    CFS_PARAM_I(demo_params, taps, "demo.taps", 4, (1, 16, CFS_PARAM_MAX_OPEN), "filter taps"),
};
static const cfs_param_table demo_table = {"demo", demo_defs, 6, sizeof(demo_params)};

static demo_params defaults(void) {
  demo_params p;
  memset(&p, 0xab, sizeof p); /* every field must be written */
  cfs_params_default(&demo_table, &p);
  return p;
}

static void format_key(const demo_params *p, const char *key, char *out, size_t outlen) {
  const cfs_param_def *d = cfs_params_find(&demo_table, key);
  assert_non_null(d);
  cfs_params_format(d, p, out, outlen);
}

static void test_defaults(void **state) {
  (void)state;
  demo_params p = defaults();
  assert_true(p.mass_kg == 0.027);
  assert_int_equal(p.rate_hz, 100);
  assert_int_equal(p.mode, 2);
  assert_string_equal(p.label, "cf2");
  char text[64];
  format_key(&p, "demo.mode", text, sizeof text);
  assert_string_equal(text, "attitude");
  format_key(&p, "demo.label", text, sizeof text);
  assert_string_equal(text, "cf2");
}

static void test_find(void **state) {
  (void)state;
  assert_ptr_equal(cfs_params_find(&demo_table, "demo.rate_hz"), &demo_defs[1]);
  assert_null(cfs_params_find(&demo_table, "rate_hz")); /* full keys only */
  assert_null(cfs_params_find(&demo_table, "demo.nope"));
}

/* %.17g text parses back to the same double, bit for bit; short values stay short. */
static void test_double_round_trip(void **state) {
  (void)state;
  static const char *const values[] = {
      "0.027", "-2.5",          "3.16e-10", "1e-300",
      "0.1",   "123456789.125", "-0",       "1.7976931348623157e308"};
  char err[256], text[64];
  for (size_t k = 0; k < sizeof values / sizeof values[0]; k++) {
    demo_params p = defaults();
    assert_int_equal(cfs_params_set(&demo_table, &p, "demo.mass", values[k], err, sizeof err), 0);
    assert_true(p.mass_kg == strtod(values[k], NULL));
    format_key(&p, "demo.mass", text, sizeof text);
    demo_params q = defaults();
    assert_int_equal(cfs_params_set(&demo_table, &q, "demo.mass", text, err, sizeof err), 0);
    assert_memory_equal(&q.mass_kg, &p.mass_kg, sizeof p.mass_kg);
  }
  demo_params p = defaults();
  assert_int_equal(cfs_params_set(&demo_table, &p, "demo.mass", "2.5", err, sizeof err), 0);
  format_key(&p, "demo.mass", text, sizeof text);
  assert_string_equal(text, "2.5");
  assert_int_equal(cfs_params_set(&demo_table, &p, "demo.mass", "240", err, sizeof err), 0);
  format_key(&p, "demo.mass", text, sizeof text);
  assert_string_equal(text, "240");
}

/* A bad value is refused with a message naming key and value, and leaves the field alone. */
static void test_double_errors(void **state) {
  (void)state;
  static const char *const bad[] = {"abc", "", "1.5x", "inf", "nan", "1e999", "0.027 kg"};
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    demo_params p = defaults();
    char err[256] = "", want[128];
    assert_int_equal(cfs_params_set(&demo_table, &p, "demo.mass", bad[k], err, sizeof err), -1);
    snprintf(want, sizeof want, "parameter 'demo.mass': '%s' is not a finite number", bad[k]);
    assert_string_equal(err, want);
    assert_true(p.mass_kg == 0.027);
  }
}

static void test_int_round_trip(void **state) {
  (void)state;
  static const char *const values[] = {"-42", "0", "1200", "9223372036854775807"};
  static const long expect[] = {-42, 0, 1200, LONG_MAX};
  char err[256], text[64];
  for (size_t k = 0; k < sizeof values / sizeof values[0]; k++) {
    demo_params p = defaults();
    assert_int_equal(cfs_params_set(&demo_table, &p, "demo.rate_hz", values[k], err, sizeof err),
                     0);
    assert_int_equal(p.rate_hz, expect[k]);
    format_key(&p, "demo.rate_hz", text, sizeof text);
    assert_string_equal(text, values[k]);
  }
  static const char *const bad[] = {"4.5", "", "12 ", "0x10", "99999999999999999999", "ten"};
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    demo_params p = defaults();
    char err[256] = "", want[128];
    assert_int_equal(cfs_params_set(&demo_table, &p, "demo.rate_hz", bad[k], err, sizeof err), -1);
    snprintf(want, sizeof want, "parameter 'demo.rate_hz': '%s' is not an integer", bad[k]);
    assert_string_equal(err, want);
    assert_int_equal(p.rate_hz, 100);
  }
}

static void test_enum_round_trip(void **state) {
  (void)state;
  char err[256] = "", text[64];
  for (int i = 0; mode_choices[i]; i++) {
    demo_params p = defaults();
    assert_int_equal(cfs_params_set(&demo_table, &p, "demo.mode", mode_choices[i], err, sizeof err),
                     0);
    assert_int_equal(p.mode, i);
    format_key(&p, "demo.mode", text, sizeof text);
    assert_string_equal(text, mode_choices[i]);
  }
  demo_params p = defaults();
  assert_int_equal(cfs_params_set(&demo_table, &p, "demo.mode", "Rate", err, sizeof err), -1);
  assert_string_equal(err, "parameter 'demo.mode': 'Rate' is not one of: off, rate, attitude");
  assert_int_equal(p.mode, 2);
}

static void test_string_round_trip(void **state) {
  (void)state;
  char err[256] = "", text[CFS_PARAM_STRLEN + 8], longest[CFS_PARAM_STRLEN + 1];
  demo_params p = defaults();
  assert_int_equal(cfs_params_set(&demo_table, &p, "demo.label", "cf2 #7", err, sizeof err), 0);
  format_key(&p, "demo.label", text, sizeof text);
  assert_string_equal(text, "cf2 #7");
  assert_int_equal(cfs_params_set(&demo_table, &p, "demo.label", "", err, sizeof err), 0);
  assert_string_equal(p.label, "");
  memset(longest, 'x', CFS_PARAM_STRLEN - 1); /* 63 characters fit */
  longest[CFS_PARAM_STRLEN - 1] = '\0';
  assert_int_equal(cfs_params_set(&demo_table, &p, "demo.label", longest, err, sizeof err), 0);
  format_key(&p, "demo.label", text, sizeof text);
  assert_string_equal(text, longest);
  longest[CFS_PARAM_STRLEN - 1] = 'x'; /* 64 do not */
  longest[CFS_PARAM_STRLEN] = '\0';
  assert_int_equal(cfs_params_set(&demo_table, &p, "demo.label", longest, err, sizeof err), -1);
  assert_string_equal(err, "parameter 'demo.label': value longer than 63 characters");
  assert_int_equal(strlen(p.label), CFS_PARAM_STRLEN - 1);
}

static void test_unknown_key(void **state) {
  (void)state;
  demo_params p = defaults();
  char err[256] = "";
  assert_int_equal(cfs_params_set(&demo_table, &p, "demo.nope", "1", err, sizeof err), -1);
  assert_string_equal(err, "unknown parameter 'demo.nope' (did you mean 'demo.mode'?)");
  assert_int_equal(cfs_params_set(&demo_table, &p, "demo.rat_hz", "1", err, sizeof err), -1);
  assert_string_equal(err, "unknown parameter 'demo.rat_hz' (did you mean 'demo.rate_hz'?)");
  /* nothing near: no guess */
  assert_int_equal(cfs_params_set(&demo_table, &p, "demo.xyzzy", "1", err, sizeof err), -1);
  assert_string_equal(err, "unknown parameter 'demo.xyzzy'");
}

/* A value outside its range is refused naming key, value, the bound and the help text, and
 * leaves the field alone; the bounds themselves are accepted unless open. */
static void test_range(void **state) {
  (void)state;
  static const struct {
    const char *key, *value, *err; /* err NULL: accepted */
  } cases[] = {
      {"demo.gain", "0", "demo.gain = 0: must be > 0 (loop gain, 1)"},
      {"demo.gain", "-1e-300", "demo.gain = -1e-300: must be > 0 (loop gain, 1)"},
      {"demo.gain", "1e-300", NULL},
      {"demo.gain", "10", NULL},
      {"demo.gain", "10.000001", "demo.gain = 10.000001: must be <= 10 (loop gain, 1)"},
      {"demo.taps", "1", NULL},
      {"demo.taps", "0", "demo.taps = 0: must be >= 1 (filter taps)"},
      {"demo.taps", "15", NULL},
      {"demo.taps", "16", "demo.taps = 16: must be < 16 (filter taps)"},
      {"demo.rate_hz", "-9223372036854775808", NULL},
      {"demo.mass", "-1.7976931348623157e308", NULL},
  };
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    demo_params p = defaults(), before = p;
    char err[256] = "";
    int rc = cfs_params_set(&demo_table, &p, cases[k].key, cases[k].value, err, sizeof err);
    if (!cases[k].err) {
      assert_int_equal(rc, 0);
      continue;
    }
    assert_int_equal(rc, -1);
    assert_string_equal(err, cases[k].err);
    assert_memory_equal(&p, &before, sizeof p);
  }
  char text[64];
  cfs_params_format_range(cfs_params_find(&demo_table, "demo.gain"), text, sizeof text);
  assert_string_equal(text, "(0, 10]");
  cfs_params_format_range(cfs_params_find(&demo_table, "demo.taps"), text, sizeof text);
  assert_string_equal(text, "[1, 16)");
  cfs_params_format_range(cfs_params_find(&demo_table, "demo.mode"), text, sizeof text);
  assert_string_equal(text, "off, rate, attitude");
}

/* The run table's documented defaults. */
static void test_run_defaults(void **state) {
  (void)state;
  cfs_run_params r;
  memset(&r, 0xab, sizeof r);
  cfs_params_default(&cfs_run_param_table, &r);
  assert_int_equal(r.object, CFS_OBJECT_WHITEBOX);
  assert_int_equal(r.seed, 1);
  assert_int_equal(r.rows, 240);
  assert_int_equal(r.row_rate_hz, 240);
  assert_int_equal(r.vehicles, 1);
  assert_int_equal(r.record, 1);
  assert_int_equal(r.window, 32);
  assert_int_equal(r.exec, CFS_EXEC_LISTENER);
  assert_true(r.realtime == 0.0);
  assert_true(r.start_timeout_s == 20.0);
  assert_true(r.stall_timeout_s == 5.0);
  assert_true(r.lease_s == 0.25);
  assert_true(r.start_x == 0.0 && r.start_y == 0.0 && r.start_z == 2.0);
  char text[64];
  cfs_params_format(cfs_params_find(&cfs_run_param_table, "object"), &r, text, sizeof text);
  assert_string_equal(text, "whitebox");
  cfs_params_format(cfs_params_find(&cfs_run_param_table, "run.lease_s"), &r, text, sizeof text);
  assert_string_equal(text, "0.25");
}

/* Window, pacing, timeouts, lease and recording change how a run executes, never its results. */
static void test_run_affects_results(void **state) {
  (void)state;
  static const char *const execution[] = {"run.window",          "run.realtime",
                                          "run.start_timeout_s", "run.stall_timeout_s",
                                          "run.lease_s",         "run.record"};
  for (size_t k = 0; k < sizeof execution / sizeof execution[0]; k++)
    assert_int_equal(cfs_run_param_affects_results(execution[k]), 0);
  static const char *const results[] = {"run.seed", "run.rows", "object", "physics.mass",
                                        "run.start_z"};
  for (size_t k = 0; k < sizeof results / sizeof results[0]; k++)
    assert_int_equal(cfs_run_param_affects_results(results[k]), 1);
}

static int load_run(const char *yaml, cfs_run_params *run, char *err, size_t errlen) {
  cfs_scenario sc;
  memset(&sc, 0, sizeof sc);
  int rc = cfs_scenario_parse(&sc, yaml, strlen(yaml), "run.yaml", err, errlen);
  if (rc == 0) rc = cfs_run_params_load(&sc, run, err, errlen);
  cfs_scenario_free(&sc);
  return rc;
}

static void test_run_load(void **state) {
  (void)state;
  cfs_run_params r;
  char err[512] = "";
  assert_int_equal(
      load_run("run: {rows: 10, window: 64}\nphysics: {mass: 0.03}\n", &r, err, sizeof err), 0);
  assert_int_equal(r.rows, 10);
  assert_int_equal(r.window, 64); /* other sections are not the run table's business */
  assert_int_equal(load_run("trajectory: {rows: 96}\nrun: {rows: 10}\n", &r, err, sizeof err), 0);
  assert_int_equal(r.rows, 96); /* trajectory.rows wins */
}

static void test_run_load_errors(void **state) {
  (void)state;
  cfs_run_params r;
  char err[512] = "";
  assert_int_equal(load_run("run:\n  rows: 48\n  windw: 2\n", &r, err, sizeof err), -1);
  assert_string_equal(err,
                      "run.yaml:3: unknown parameter 'run.windw' (did you mean 'run.window'?)");
  assert_int_equal(load_run("run: {vehicles: 0}\n", &r, err, sizeof err), -1);
  assert_string_equal(err, "run.yaml:1: run.vehicles = 0: must be >= 1 (number of vehicles)");
  assert_int_equal(load_run("run: {vehicles: 257}\n", &r, err, sizeof err), -1);
  assert_string_equal(err, "run.yaml:1: run.vehicles = 257: must be <= 256 (number of vehicles)");
  assert_int_equal(load_run("run: {window: 0}\n", &r, err, sizeof err), -1);
  assert_contains(err, "run.yaml:1: run.window = 0: must be >= 1 (lockstep window");
  /* bounded so the run length in ticks fits int64 (found by fuzz_scenario) */
  /* bounded so the run length in ticks fits int64 (found by fuzz_scenario), and far below: a
   * run of 2^31 - 1 rows would log about a terabyte */
  assert_int_equal(load_run("run: {rows: 10000000}\n", &r, err, sizeof err), 0);
  assert_int_equal(cfs_run_end_tick(&r, UINT32_MAX), 10000000LL * (UINT32_MAX / 240));
  const char *too_large[] = {"run: {rows: 2147483647}\n", "run: {window: 2147483648}\n",
                             "run: {row_rate_hz: 4294967296}\n"};
  for (size_t i = 0; i < sizeof too_large / sizeof too_large[0]; i++) {
    assert_int_equal(load_run(too_large[i], &r, err, sizeof err), -1);
    assert_contains(err, ": must be <= ");
  }
  assert_int_equal(load_run("trajectory: {rows: 4210592024325259264}\n", &r, err, sizeof err), -1);
  assert_contains(err, "trajectory.rows: run.rows = 4210592024325259264: must be <= 10000000");
  assert_int_equal(load_run("trajectory: {rows: x}\n", &r, err, sizeof err), -1);
  assert_string_equal(err, "trajectory.rows: parameter 'run.rows': 'x' is not an integer");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_defaults),
      cmocka_unit_test(test_find),
      cmocka_unit_test(test_double_round_trip),
      cmocka_unit_test(test_double_errors),
      cmocka_unit_test(test_int_round_trip),
      cmocka_unit_test(test_enum_round_trip),
      cmocka_unit_test(test_string_round_trip),
      cmocka_unit_test(test_unknown_key),
      cmocka_unit_test(test_range),
      cmocka_unit_test(test_run_defaults),
      cmocka_unit_test(test_run_affects_results),
      cmocka_unit_test(test_run_load),
      cmocka_unit_test(test_run_load_errors),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
