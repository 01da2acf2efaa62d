/* cfs_scenario_write + cfs_scenario_load: the resolved scenario the launcher writes for every
 * participant must load back to the same name, clients, entries and digest, whatever the values
 * contain. */
#include "runtime_test.h"

#include "cfs_scenario.h"

/* Writes sc to a temporary file and loads it back into out. */
static void write_and_reload(const cfs_scenario *sc, cfs_scenario *out) {
  char path[64], err[1024] = "";
  write_temp_yaml("", path, sizeof path);
  assert_int_equal(cfs_scenario_write(sc, path, err, sizeof err), 0);
  int rc = cfs_scenario_load(out, path, err, sizeof err);
  if (rc != 0) print_error("reload: %s\n", err);
  assert_int_equal(unlink(path), 0);
  assert_int_equal(rc, 0);
}

static void assert_same_scenario(const cfs_scenario *a, const cfs_scenario *b) {
  assert_string_equal(a->name, b->name);
  assert_int_equal(a->n_clients, b->n_clients);
  for (size_t i = 0; i < a->n_clients; i++)
    assert_string_equal(a->clients[i], b->clients[i]);
  assert_int_equal(a->n_entries, b->n_entries);
  for (size_t i = 0; i < a->n_entries; i++) {
    assert_string_equal(a->entries[i].key, b->entries[i].key);
    assert_string_equal(a->entries[i].value, b->entries[i].value);
  }
  assert_true(cfs_scenario_digest(a) == cfs_scenario_digest(b));
}

static void test_round_trip(void **state) {
  (void)state;
  cfs_scenario sc, back;
  char path[64], err[1024] = "";
  write_temp_yaml("name: test/demo\n"
                  "object: none\n"
                  "clients: [\"chain_a:cfsim-testchain\", \"chain_b:cfsim-testchain "
                  "--type-hash 1234\"]\n"
                  "physics:\n  mass: 0.027\n  rotor: {kf: 3.16e-10}\n"
                  "run: {rows: 48, window: 64}\n"
                  "test: {hang_name: chain_c, gain: 0.5}\n",
                  path, sizeof path);
  assert_int_equal(cfs_scenario_load(&sc, path, err, sizeof err), 0);
  assert_int_equal(unlink(path), 0);
  assert_int_equal(cfs_scenario_set(&sc, "run.rows=96", err, sizeof err), 0);
  assert_int_equal(cfs_scenario_set(&sc, "run.seed=9", err, sizeof err), 0);
  write_and_reload(&sc, &back);
  assert_same_scenario(&sc, &back);
  assert_string_equal(cfs_scenario_get(&back, "run.rows"), "96");
  assert_string_equal(cfs_scenario_get(&back, "physics.rotor.kf"), "3.16e-10");
  cfs_scenario_free(&sc);
  cfs_scenario_free(&back);
}

/* String parameters may hold quotes, backslashes and YAML punctuation (paths, labels). */
static void test_round_trip_special_characters(void **state) {
  (void)state;
  static const char *const values[] = {"say \"hi\"",     "C:\\temp\\x", "a: b # c",
                                       "[not, a, list]", "'single'",    "tab\\tliteral"};
  for (size_t k = 0; k < sizeof values / sizeof values[0]; k++) {
    cfs_scenario sc, back;
    char set[128], err[1024] = "";
    memset(&sc, 0, sizeof sc);
    snprintf(sc.name, sizeof sc.name, "test/special");
    snprintf(set, sizeof set, "test.hang_name=%s", values[k]);
    assert_int_equal(cfs_scenario_set(&sc, set, err, sizeof err), 0);
    write_and_reload(&sc, &back);
    assert_same_scenario(&sc, &back);
    assert_string_equal(cfs_scenario_get(&back, "test.hang_name"), values[k]);
    cfs_scenario_free(&sc);
    cfs_scenario_free(&back);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_round_trip),
      cmocka_unit_test(test_round_trip_special_characters),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
