/* cfs_scenario: YAML scenarios flattened to dotted keys. Errors must point at file:line (or
 * --set) and name the key; the whole-scenario check (cfs_registry_check) refuses unknown keys and
 * bad values; built-in names; the order-independent digest. Scenario files are written to /tmp. */
#include "runtime_test.h"

#include <sys/stat.h>

#include "cfs_registry.h"
#include "cfs_scenario.h"

/* Loads yaml from a fresh temporary file; the file name goes to path. Returns the load result;
 * on success the caller frees sc. */
static int load_text(const char *yaml, cfs_scenario *sc, char *path, size_t pathlen, char *err,
                     size_t errlen) {
  write_temp_yaml(yaml, path, pathlen);
  int rc = cfs_scenario_load(sc, path, err, errlen);
  assert_int_equal(unlink(path), 0);
  return rc;
}

/* Loads yaml (which must parse) and runs the whole-scenario check; returns the check. */
static int check_text(const char *yaml, char *path, size_t pathlen, char *err, size_t errlen) {
  cfs_scenario sc;
  assert_int_equal(load_text(yaml, &sc, path, pathlen, err, errlen), 0);
  int rc = cfs_registry_check(&sc, err, errlen);
  cfs_scenario_free(&sc);
  return rc;
}

/* "path:line: what": the expected message for a file error. */
static void expect_at(const char *err, const char *path, int line, const char *what) {
  char want[1024];
  snprintf(want, sizeof want, "%s:%d: %s", path, line, what);
  assert_string_equal(err, want);
}

static void test_yaml_syntax_errors(void **state) {
  (void)state;
  cfs_scenario sc;
  char path[64], err[1024] = "";
  assert_int_equal(
      load_text("name: t\nrun:\n  rows: 10: 20\n", &sc, path, sizeof path, err, sizeof err), -1);
  expect_at(err, path, 3, "mapping values are not allowed in this context");
  assert_int_equal(load_text("name: t\nrun:\n\trows: 1\n", &sc, path, sizeof path, err, sizeof err),
                   -1);
  expect_at(err, path, 3, "found character that cannot start any token");
  assert_int_equal(load_text("a: 1\n---\nb: 2\n", &sc, path, sizeof path, err, sizeof err), -1);
  expect_at(err, path, 2, "only one YAML document is allowed");
  assert_int_equal(load_text("a: &x 1\nb: *x\n", &sc, path, sizeof path, err, sizeof err), -1);
  expect_at(err, path, 2, "YAML aliases are not supported");
}

static void test_wrong_shapes(void **state) {
  (void)state;
  cfs_scenario sc;
  char path[64], err[1024] = "";
  assert_int_equal(
      load_text("name: t\nrun:\n  rows: [1, 2]\n", &sc, path, sizeof path, err, sizeof err), -1);
  expect_at(err, path, 3, "'run.rows': lists are only allowed for 'clients'");
  assert_int_equal(load_text("- a\n- b\n", &sc, path, sizeof path, err, sizeof err), -1);
  expect_at(err, path, 1, "'(document)': lists are only allowed for 'clients'");
  assert_int_equal(
      load_text("name: t\nclients: trajectory\n", &sc, path, sizeof path, err, sizeof err), -1);
  expect_at(err, path, 2, "clients must be a list, e.g. [trajectory]");
  assert_int_equal(load_text("clients: [{a: 1}]\n", &sc, path, sizeof path, err, sizeof err), -1);
  expect_at(err, path, 1, "clients must be a list of names");
  assert_int_equal(load_text("run:\n  bad-key: 1\n", &sc, path, sizeof path, err, sizeof err), -1);
  expect_at(err, path, 2, "'bad-key' is not a valid key (letters, digits, '_', '.')");
  assert_int_equal(
      load_text("run:\n  rows:\nobject: ode\n", &sc, path, sizeof path, err, sizeof err), -1);
  expect_at(err, path, 2, "'run.rows' has no value");
}

/* Unknown keys are errors, not ignored: the message names the file, the line and the key. */
static void test_unknown_key(void **state) {
  (void)state;
  char path[64], err[1024] = "";
  assert_int_equal(
      check_text("name: t\nrun:\n  rows: 10\n  bogus: 3\n", path, sizeof path, err, sizeof err),
      -1);
  expect_at(err, path, 4, "unknown parameter 'run.bogus'");
  assert_int_equal(
      check_text("name: t\nphysiks:\n  mass: 0.03\n", path, sizeof path, err, sizeof err), -1);
  expect_at(err, path, 3, "unknown parameter 'physiks.mass' (did you mean 'physics.mass'?)");
  assert_int_equal(
      check_text("name: t\ncontroller:\n  rate_rol_kp: 2\n", path, sizeof path, err, sizeof err),
      -1);
  expect_at(err, path, 3,
            "unknown parameter 'controller.rate_rol_kp' (did you mean 'controller.rate_roll_kp'?)");
}

/* A key written twice is refused naming both lines, at any depth and in flow style: YAML forbids
 * it and libyaml would let the last one win silently. */
static void test_duplicate_key(void **state) {
  (void)state;
  cfs_scenario sc;
  char path[64], err[1024] = "", want[256];
  assert_int_equal(load_text("name: t\nphysics:\n  mass: 0.03\n  gravity: 9.8\n  mass: 0.05\n", &sc,
                             path, sizeof path, err, sizeof err),
                   -1);
  snprintf(want, sizeof want, "duplicate key 'physics.mass' (first at %s:3)", path);
  expect_at(err, path, 5, want);
  assert_int_equal(load_text("name: t\nrun: {rows: 10}\nobject: ode\nrun:\n  window: 2\n", &sc,
                             path, sizeof path, err, sizeof err),
                   -1);
  snprintf(want, sizeof want, "duplicate key 'run' (first at %s:2)", path);
  expect_at(err, path, 4, want);
  assert_int_equal(load_text("name: a\nname: b\n", &sc, path, sizeof path, err, sizeof err), -1);
  snprintf(want, sizeof want, "duplicate key 'name' (first at %s:1)", path);
  expect_at(err, path, 2, want);
  assert_int_equal(load_text("run: {rows: 1, rows: 2}\n", &sc, path, sizeof path, err, sizeof err),
                   -1);
  snprintf(want, sizeof want, "duplicate key 'run.rows' (first at %s:1)", path);
  expect_at(err, path, 1, want);
  /* the same leaf under different sections is no duplicate */
  assert_int_equal(load_text("physics: {gravity: 9.8}\nsensors: {gravity: 9.8}\n", &sc, path,
                             sizeof path, err, sizeof err),
                   0);
  cfs_scenario_free(&sc);
}

/* A name that does not fit is refused, never cut short. */
static void test_long_name(void **state) {
  (void)state;
  cfs_scenario sc;
  char path[64], err[1024] = "";
  static char yaml[70000], name[65536];
  memset(name, 'n', sizeof name - 1);
  name[sizeof name - 1] = '\0';
  snprintf(yaml, sizeof yaml, "name: %s\n", name);
  assert_int_equal(load_text(yaml, &sc, path, sizeof path, err, sizeof err), -1);
  expect_at(err, path, 1, "name is 65535 characters long; at most 63");
  name[63] = '\0';
  snprintf(yaml, sizeof yaml, "name: %s\n", name);
  assert_int_equal(load_text(yaml, &sc, path, sizeof path, err, sizeof err), 0);
  assert_string_equal(sc.name, name);
  cfs_scenario_free(&sc);
  /* the scenario argument itself */
  name[63] = 'n';
  assert_int_equal(cfs_scenario_load(&sc, name, err, sizeof err), -1);
  assert_contains(err, "name or path is 65535 characters long; at most ");
}

/* A file without name: is named by its path; a path too long for a name is refused (two long
 * paths cut to 63 characters could log the same name), and a name: key makes it fine. */
static void test_long_path_needs_name(void **state) {
  (void)state;
  char dir[] = "/tmp/cfsim-test-scenario.XXXXXX", path[256], err[1024] = "";
  assert_non_null(mkdtemp(dir));
  snprintf(path, sizeof path, "%s/%s.yaml", dir,
           "a-scenario-file-whose-path-is-longer-than-a-scenario-name-may-be");
  assert_true(strlen(path) > 63);
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  fputs("run: {rows: 10}\n", f);
  assert_int_equal(fclose(f), 0);
  cfs_scenario sc;
  assert_int_equal(cfs_scenario_load(&sc, path, err, sizeof err), -1);
  assert_contains(err, "has no 'name:' and its path is");
  assert_contains(err, "give it a name: key");
  f = fopen(path, "w");
  assert_non_null(f);
  fputs("name: long/path\nrun: {rows: 10}\n", f);
  assert_int_equal(fclose(f), 0);
  assert_int_equal(cfs_scenario_load(&sc, path, err, sizeof err), 0);
  assert_string_equal(sc.name, "long/path");
  cfs_scenario_free(&sc);
  assert_int_equal(unlink(path), 0);
  assert_int_equal(rmdir(dir), 0);
}

/* Every numeric parameter of every table has a range holding its default; every built-in
 * scenario passes the whole-scenario check with those ranges. */
static void test_ranges_and_builtins(void **state) {
  (void)state;
  size_t n;
  const cfs_param_table *const *t = cfs_registry_tables(&n);
  size_t numeric = 0;
  for (size_t i = 0; i < n; i++)
    for (size_t k = 0; k < t[i]->n_defs; k++) {
      const cfs_param_def *d = &t[i]->defs[k];
      assert_true(d->help && d->help[0]);
      if (d->type != CFS_PARAM_DOUBLE && d->type != CFS_PARAM_INT) continue;
      numeric++;
      char err[512] = "", text[64];
      snprintf(text, sizeof text, "%.17g", d->def);
      if (d->range.min >= d->range.max || cfs_params_check_range(d, d->def, text, err, sizeof err))
        fail_msg("%s: default %s outside its range: %s", d->key, text, err);
    }
  assert_true(numeric > 200);
  char names[4096], err[1024] = "";
  cfs_scenario_list_builtin(names, sizeof names);
  size_t checked = 0;
  for (char *save = NULL, *name = strtok_r(names, ", ", &save); name;
       name = strtok_r(NULL, ", ", &save)) {
    cfs_scenario sc;
    assert_int_equal(cfs_scenario_load(&sc, name, err, sizeof err), 0);
    if (cfs_registry_check(&sc, err, sizeof err) != 0) fail_msg("%s: %s", name, err);
    cfs_scenario_free(&sc);
    checked++;
  }
  assert_true(checked >= 10);
}

/* Values found hostile by trials (issues 12, 16, 17): each refused, naming the key and the bound.
 */
static void test_hostile_values(void **state) {
  (void)state;
  static const struct {
    const char *set, *want;
  } cases[] = {
      {"physics.mass=0", "--set: physics.mass = 0: must be >= 0.001 (vehicle mass, kg)"},
      {"physics.mass=-0.03", "--set: physics.mass = -0.03: must be >= 0.001 (vehicle mass, kg)"},
      {"physics.mass=1e-300", "--set: physics.mass = 1e-300: must be >= 0.001"},
      {"physics.mass=1e308", "--set: physics.mass = 1e308: must be <= 10"},
      {"fw_motor.cf21_mass=-0.033", "--set: fw_motor.cf21_mass = -0.033: must be >= 0.001"},
      {"physics.pwm_factor=0", "--set: physics.pwm_factor = 0: must be >= 0.1"},
      {"run.start_z=-1", "--set: run.start_z = -1: must be >= 0"},
      {"run.realtime=-1", "--set: run.realtime = -1: must be >= 0"},
      {"run.window=0", "--set: run.window = 0: must be >= 1"},
      {"run.window=1000000000", "--set: run.window = 1000000000: must be <= 4096"},
      {"trajectory.rows=2147483647", "--set: trajectory.rows = 2147483647: must be <= 10000000"},
      {"run.lease_s=0", "--set: run.lease_s = 0: must be >= 0.05"},
      {"run.lease_s=-1", "--set: run.lease_s = -1: must be >= 0.05"},
      {"run.stall_timeout_s=0", "--set: run.stall_timeout_s = 0: must be >= 0.5"},
      {"physics.gravity=nan", "--set: parameter 'physics.gravity': 'nan' is not a finite number"},
  };
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    cfs_scenario sc;
    char err[1024] = "";
    assert_int_equal(cfs_scenario_load(&sc, "paper/line", err, sizeof err), 0);
    assert_int_equal(cfs_scenario_set(&sc, cases[k].set, err, sizeof err), 0);
    assert_int_equal(cfs_registry_check(&sc, err, sizeof err), -1);
    assert_contains(err, cases[k].want);
    cfs_scenario_free(&sc);
  }
}

static void test_wrong_type_and_enum(void **state) {
  (void)state;
  char path[64], err[1024] = "";
  assert_int_equal(
      check_text("name: t\nphysics:\n  mass: abc\n", path, sizeof path, err, sizeof err), -1);
  expect_at(err, path, 3, "parameter 'physics.mass': 'abc' is not a finite number");
  assert_int_equal(check_text("name: t\nrun: {rows: many}\n", path, sizeof path, err, sizeof err),
                   -1);
  expect_at(err, path, 2, "parameter 'run.rows': 'many' is not an integer");
  assert_int_equal(check_text("name: t\nobject: blackbox\n", path, sizeof path, err, sizeof err),
                   -1);
  expect_at(err, path, 2,
            "parameter 'object': 'blackbox' is not one of: whitebox, ode, none, crazyflie");
}

static void test_set_errors(void **state) {
  (void)state;
  cfs_scenario sc;
  memset(&sc, 0, sizeof sc);
  char err[1024] = "";
  assert_int_equal(cfs_scenario_set(&sc, "run.rows", err, sizeof err), -1);
  assert_string_equal(err, "--set 'run.rows': expected key=value");
  assert_int_equal(cfs_scenario_set(&sc, "=5", err, sizeof err), -1);
  assert_string_equal(err, "--set '=5': expected key=value");
  assert_int_equal(cfs_scenario_set(&sc, "run.rows=", err, sizeof err), -1);
  assert_string_equal(err, "--set 'run.rows=': expected key=value");
  assert_int_equal(cfs_scenario_set(&sc, "run..rows=5", err, sizeof err), -1);
  assert_string_equal(err, "--set 'run..rows=5': 'run..rows' is not a valid key");
  assert_int_equal(sc.n_entries, 0);
  /* a well-formed --set of an unknown key or a bad value fails the whole-scenario check */
  assert_int_equal(cfs_scenario_set(&sc, "run.nope=1", err, sizeof err), 0);
  assert_int_equal(cfs_registry_check(&sc, err, sizeof err), -1);
  assert_string_equal(err, "--set: unknown parameter 'run.nope'");
  cfs_scenario_free(&sc);
  assert_int_equal(cfs_scenario_set(&sc, "run.rows=many", err, sizeof err), 0);
  assert_int_equal(cfs_registry_check(&sc, err, sizeof err), -1);
  assert_string_equal(err, "--set: parameter 'run.rows': 'many' is not an integer");
  cfs_scenario_free(&sc);
}

/* --set replaces the file's entry (one entry per key) and becomes its source. */
static void test_set_overrides(void **state) {
  (void)state;
  cfs_scenario sc;
  char path[64], err[1024] = "";
  assert_int_equal(
      load_text("name: t\nrun:\n  rows: 10\n", &sc, path, sizeof path, err, sizeof err), 0);
  assert_int_equal(cfs_scenario_set(&sc, "run.rows=20", err, sizeof err), 0);
  assert_int_equal(cfs_scenario_set(&sc, "test.hang_name=a=b", err, sizeof err), 0);
  assert_int_equal(sc.n_entries, 2);
  assert_string_equal(cfs_scenario_get(&sc, "run.rows"), "20");
  assert_string_equal(sc.entries[0].where, "--set");
  assert_string_equal(cfs_scenario_get(&sc, "test.hang_name"), "a=b"); /* first '=' splits */
  assert_null(cfs_scenario_get(&sc, "run.window"));
  assert_int_equal(cfs_registry_check(&sc, err, sizeof err), 0);
  cfs_scenario_free(&sc);
}

static void test_unknown_builtin(void **state) {
  (void)state;
  cfs_scenario sc;
  char err[2048] = "";
  assert_int_equal(cfs_scenario_load(&sc, "paper/nosuch", err, sizeof err), -1);
  assert_contains(err, "unknown scenario 'paper/nosuch': no such file and no built-in of that "
                       "name (built-in: ");
  assert_contains(err, "paper/line");
  assert_contains(err, "test/chain");
  /* names may not climb out of the scenario directory */
  assert_int_equal(cfs_scenario_load(&sc, "../scenarios/test/chain", err, sizeof err), -1);
  assert_contains(err, "unknown scenario '../scenarios/test/chain'");
}

/* With CFSIM_SCENARIO_DIR the list is exactly the .yaml files there, subdirectories prefixed. */
static void test_builtin_dir_override(void **state) {
  (void)state;
  char dir[] = "/tmp/cfsim-rt-dir-XXXXXX", sub[64], file[96], other[96], err[1024] = "";
  assert_non_null(mkdtemp(dir));
  snprintf(sub, sizeof sub, "%s/demo", dir);
  snprintf(file, sizeof file, "%s/demo/hover.yaml", dir);
  snprintf(other, sizeof other, "%s/notes.txt", dir);
  assert_int_equal(mkdir(sub, 0700), 0);
  FILE *f = fopen(file, "w");
  assert_non_null(f);
  assert_true(fputs("run: {rows: 3}\n", f) >= 0);
  assert_int_equal(fclose(f), 0);
  f = fopen(other, "w");
  assert_non_null(f);
  assert_int_equal(fclose(f), 0);
  assert_int_equal(setenv("CFSIM_SCENARIO_DIR", dir, 1), 0);
  cfs_scenario sc;
  assert_int_equal(cfs_scenario_load(&sc, "demo/nosuch", err, sizeof err), -1);
  assert_string_equal(err, "unknown scenario 'demo/nosuch': no such file and no built-in of that "
                           "name (built-in: demo/hover)");
  assert_int_equal(cfs_scenario_load(&sc, "demo/hover", err, sizeof err), 0);
  assert_string_equal(sc.name, "demo/hover"); /* no name: key, the built-in name */
  assert_string_equal(cfs_scenario_get(&sc, "run.rows"), "3");
  cfs_scenario_free(&sc);
  assert_int_equal(unsetenv("CFSIM_SCENARIO_DIR"), 0);
  assert_int_equal(unlink(file), 0);
  assert_int_equal(unlink(other), 0);
  assert_int_equal(rmdir(sub), 0);
  assert_int_equal(rmdir(dir), 0);
}

static void test_builtin_chain(void **state) {
  (void)state;
  cfs_scenario sc;
  char err[1024] = "";
  assert_int_equal(cfs_scenario_load(&sc, "test/chain", err, sizeof err), 0);
  assert_string_equal(sc.name, "test/chain");
  assert_int_equal(sc.n_clients, 4);
  assert_string_equal(sc.clients[1], "chain_b:cfsim-testchain");
  assert_string_equal(cfs_scenario_get(&sc, "run.rows"), "600");
  assert_string_equal(cfs_scenario_get(&sc, "object"), "none");
  assert_int_equal(cfs_registry_check(&sc, err, sizeof err), 0);
  cfs_scenario_free(&sc);
}

static const char nested_yaml[] = "name: demo\n"                                     /* 1 */
                                  "description: free text, not a parameter\n"        /* 2 */
                                  "object: ode\n"                                    /* 3 */
                                  "clients: [trajectory, \"chain_b:cfsim-testchain " /* 4 */
                                  "--type-hash 1234\"]\n"                            /*   */
                                  "physics:\n"                                       /* 5 */
                                  "  rotor:\n"                                       /* 6 */
                                  "    kf: 3.16e-10\n"                               /* 7 */
                                  "  mass: 0.027\n"                                  /* 8 */
                                  "run: {rows: 48, seed: 7}\n";                      /* 9 */

static void assert_entry(const cfs_scenario *sc, size_t i, const char *key, const char *value,
                         const char *path, int line) {
  char where[600];
  snprintf(where, sizeof where, "%s:%d", path, line);
  assert_true(i < sc->n_entries);
  assert_string_equal(sc->entries[i].key, key);
  assert_string_equal(sc->entries[i].value, value);
  assert_string_equal(sc->entries[i].where, where);
}

static void test_nested_keys_and_clients(void **state) {
  (void)state;
  cfs_scenario sc;
  char path[64], err[1024] = "";
  assert_int_equal(load_text(nested_yaml, &sc, path, sizeof path, err, sizeof err), 0);
  assert_string_equal(sc.name, "demo");
  assert_string_equal(sc.path, path);
  assert_int_equal(sc.n_clients, 2);
  assert_string_equal(sc.clients[0], "trajectory");
  assert_string_equal(sc.clients[1], "chain_b:cfsim-testchain --type-hash 1234");
  assert_int_equal(sc.n_entries, 5);
  assert_entry(&sc, 0, "object", "ode", path, 3);
  assert_entry(&sc, 1, "physics.rotor.kf", "3.16e-10", path, 7);
  assert_entry(&sc, 2, "physics.mass", "0.027", path, 8);
  assert_entry(&sc, 3, "run.rows", "48", path, 9);
  assert_entry(&sc, 4, "run.seed", "7", path, 9);
  assert_null(cfs_scenario_get(&sc, "description"));
  assert_null(cfs_scenario_get(&sc, "name"));
  cfs_scenario_free(&sc);
  /* block list of clients, and keys after a nested mapping closes */
  assert_int_equal(load_text("clients:\n  - trajectory\n  - \"chain_a:cfsim-testchain\"\n"
                             "a:\n  b:\n    c: 1\n  d: 2\ne: 3\n",
                             &sc, path, sizeof path, err, sizeof err),
                   0);
  assert_int_equal(sc.n_clients, 2);
  assert_string_equal(sc.clients[1], "chain_a:cfsim-testchain");
  assert_int_equal(sc.n_entries, 3);
  assert_entry(&sc, 0, "a.b.c", "1", path, 6);
  assert_entry(&sc, 1, "a.d", "2", path, 7);
  assert_entry(&sc, 2, "e", "3", path, 8);
  assert_string_equal(sc.name, path); /* no name: key, the file's name */
  cfs_scenario_free(&sc);
}

static uint64_t digest_of(const char *yaml) {
  cfs_scenario sc;
  char err[512] = "";
  memset(&sc, 0, sizeof sc);
  assert_int_equal(cfs_scenario_parse(&sc, yaml, strlen(yaml), "digest.yaml", err, sizeof err), 0);
  uint64_t d = cfs_scenario_digest(&sc);
  cfs_scenario_free(&sc);
  return d;
}

/* Eight levels is the limit and keeps every key (the eighth once overwrote the parser's depth;
 * found with fuzz_scenario); a ninth is refused. */
static void test_nesting_limit(void **state) {
  (void)state;
  cfs_scenario sc = {0};
  char err[1024] = "";
  const char *eight = "a: {b: {c: {d: {e: {f: {g: {h: 1}}}}}}}\nz: 2\n";
  assert_int_equal(cfs_scenario_parse(&sc, eight, strlen(eight), "deep.yaml", err, sizeof err), 0);
  assert_int_equal(sc.n_entries, 2);
  assert_string_equal(cfs_scenario_get(&sc, "a.b.c.d.e.f.g.h"), "1");
  assert_string_equal(cfs_scenario_get(&sc, "z"), "2");
  cfs_scenario_free(&sc);
  const char *nine = "a: {b: {c: {d: {e: {f: {g: {h: {i: 1}}}}}}}}\n";
  assert_int_equal(cfs_scenario_parse(&sc, nine, strlen(nine), "deep.yaml", err, sizeof err), -1);
  assert_string_equal(err, "deep.yaml:1: nested deeper than 8 levels");
}

static void test_digest(void **state) {
  (void)state;
  uint64_t base = digest_of("name: d\nclients: [a, b]\nrun: {rows: 10, seed: 3}\n"
                            "physics: {mass: 0.03}\n");
  /* same assignments in another order, and in flat form */
  assert_true(digest_of("name: d\nphysics: {mass: 0.03}\nrun: {seed: 3, rows: 10}\n"
                        "clients: [a, b]\n") == base);
  assert_true(digest_of("name: d\nclients: [a, b]\nphysics.mass: 0.03\nrun.seed: 3\n"
                        "run.rows: 10\n") == base);
  /* any change of a value, a key, a client or the name changes it */
  assert_true(digest_of("name: d\nclients: [a, b]\nrun: {rows: 10, seed: 3}\n"
                        "physics: {mass: 0.031}\n") != base);
  assert_true(digest_of("name: d\nclients: [a, b]\nrun: {rows: 10, seed: 3}\n"
                        "physics: {masss: 0.03}\n") != base);
  assert_true(digest_of("name: d\nclients: [a, c]\nrun: {rows: 10, seed: 3}\n"
                        "physics: {mass: 0.03}\n") != base);
  assert_true(digest_of("name: e\nclients: [a, b]\nrun: {rows: 10, seed: 3}\n"
                        "physics: {mass: 0.03}\n") != base);
  /* a value moving to the other key of a pair is a different scenario */
  assert_true(digest_of("name: d\nclients: [a, b]\nrun: {rows: 3, seed: 10}\n"
                        "physics: {mass: 0.03}\n") != base);
  /* --set giving the file's own value leaves the digest alone; another value does not */
  cfs_scenario sc;
  char err[512] = "";
  const char *yaml = "name: d\nclients: [a, b]\nrun: {rows: 10, seed: 3}\nphysics: {mass: 0.03}\n";
  memset(&sc, 0, sizeof sc);
  assert_int_equal(cfs_scenario_parse(&sc, yaml, strlen(yaml), "digest.yaml", err, sizeof err), 0);
  assert_int_equal(cfs_scenario_set(&sc, "run.rows=10", err, sizeof err), 0);
  assert_true(cfs_scenario_digest(&sc) == base);
  assert_int_equal(cfs_scenario_set(&sc, "run.rows=11", err, sizeof err), 0);
  assert_true(cfs_scenario_digest(&sc) != base);
  cfs_scenario_free(&sc);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_yaml_syntax_errors),
      cmocka_unit_test(test_wrong_shapes),
      cmocka_unit_test(test_unknown_key),
      cmocka_unit_test(test_duplicate_key),
      cmocka_unit_test(test_long_name),
      cmocka_unit_test(test_long_path_needs_name),
      cmocka_unit_test(test_ranges_and_builtins),
      cmocka_unit_test(test_hostile_values),
      cmocka_unit_test(test_wrong_type_and_enum),
      cmocka_unit_test(test_set_errors),
      cmocka_unit_test(test_set_overrides),
      cmocka_unit_test(test_unknown_builtin),
      cmocka_unit_test(test_builtin_dir_override),
      cmocka_unit_test(test_builtin_chain),
      cmocka_unit_test(test_nested_keys_and_clients),
      cmocka_unit_test(test_nesting_limit),
      cmocka_unit_test(test_digest),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
