/* cfs_episode: which settings may change between episodes, the episode's scenario (base +
 * settings + run.seed), and the deep copy it starts from. */
#include "runtime_test.h"

#include "cfs_episode.h"

static const char *const BASE = "name: ep\n"
                                "physics:\n  mass: 0.027\n"
                                "run:\n  start_z: 0.5\n  seed: 1\n";

static void parse_base(cfs_scenario *sc) {
  char err[256];
  assert_int_equal(cfs_scenario_parse(sc, BASE, strlen(BASE), "ep.yaml", err, sizeof err), 0);
}

static void test_keys_allowed(void **state) {
  (void)state;
  assert_true(cfs_episode_key_allowed("physics.mass"));
  assert_true(cfs_episode_key_allowed("run.start_z"));
  assert_true(cfs_episode_key_allowed("run.spacing_m"));
  assert_false(cfs_episode_key_allowed("run.vehicles")); /* who and how many take part */
  assert_false(cfs_episode_key_allowed("run.seed"));     /* the seed is its own option */
  assert_false(cfs_episode_key_allowed("object"));
  assert_false(cfs_episode_key_allowed("trajectory.rows"));    /* the run's length */
  assert_false(cfs_episode_key_allowed("controller.rate_hz")); /* the base clock */
}

static void test_add_setting(void **state) {
  (void)state;
  cfs_episode e;
  memset(&e, 0, sizeof e);
  char err[256];
  assert_int_equal(cfs_episode_add_setting(&e, "physics.mass=0.03", err, sizeof err), 0);
  assert_int_equal(e.n_settings, 1);
  assert_string_equal(e.settings[0], "physics.mass=0.03");
  assert_int_equal(cfs_episode_add_setting(&e, "physics.mass", err, sizeof err), -1);
  assert_contains(err, "expected key=value");
  assert_int_equal(cfs_episode_add_setting(&e, "=3", err, sizeof err), -1);
  for (int i = 1; i < CFS_EPISODE_MAX_SETTINGS; i++)
    assert_int_equal(cfs_episode_add_setting(&e, "physics.mass=0.03", err, sizeof err), 0);
  assert_int_equal(cfs_episode_add_setting(&e, "physics.mass=0.03", err, sizeof err), -1);
  assert_contains(err, "at most 32 settings");
}

static void test_episode_scenario(void **state) {
  (void)state;
  cfs_scenario base, ep;
  parse_base(&base);
  cfs_episode e;
  memset(&e, 0, sizeof e);
  e.episode = 3;
  e.seed = 42;
  char err[256];
  assert_int_equal(cfs_episode_add_setting(&e, "physics.mass=0.031", err, sizeof err), 0);
  assert_int_equal(cfs_episode_add_setting(&e, "run.start_z=0.8", err, sizeof err), 0);
  assert_int_equal(cfs_episode_scenario(&base, &e, &ep, err, sizeof err), 0);
  assert_string_equal(cfs_scenario_get(&ep, "physics.mass"), "0.031");
  assert_string_equal(cfs_scenario_get(&ep, "run.start_z"), "0.8");
  assert_string_equal(cfs_scenario_get(&ep, "run.seed"), "42");
  /* the base is untouched: a copy was changed */
  assert_string_equal(cfs_scenario_get(&base, "physics.mass"), "0.027");
  assert_string_equal(cfs_scenario_get(&base, "run.seed"), "1");
  assert_true(cfs_scenario_digest(&ep) != cfs_scenario_digest(&base));
  cfs_scenario_free(&ep);

  /* the same seed and no settings: the scenario as started, same digest */
  cfs_episode same;
  memset(&same, 0, sizeof same);
  same.seed = 1;
  assert_int_equal(cfs_episode_scenario(&base, &same, &ep, err, sizeof err), 0);
  assert_true(cfs_scenario_digest(&ep) == cfs_scenario_digest(&base));
  cfs_scenario_free(&ep);

  /* a fixed key is refused, named */
  cfs_episode bad;
  memset(&bad, 0, sizeof bad);
  bad.episode = 2;
  assert_int_equal(cfs_episode_add_setting(&bad, "run.vehicles=4", err, sizeof err), 0);
  assert_int_equal(cfs_episode_scenario(&base, &bad, &ep, err, sizeof err), -1);
  assert_contains(err, "episode 2 setting 'run.vehicles=4': 'run.vehicles' is fixed");
  cfs_scenario_free(&base);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_keys_allowed),
      cmocka_unit_test(test_add_setting),
      cmocka_unit_test(test_episode_scenario),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
