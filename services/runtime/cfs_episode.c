/* cfs_episode: the scenario of a new episode. */
#include "cfs_episode.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int cfs_episode_add_setting(cfs_episode *e, const char *assignment, char *err, size_t errlen) {
  const char *eq = strchr(assignment, '=');
  if (!eq || eq == assignment || !eq[1]) {
    snprintf(err, errlen, "episode setting '%s': expected key=value", assignment);
    return -1;
  }
  if (e->n_settings == CFS_EPISODE_MAX_SETTINGS) {
    snprintf(err, errlen, "episode setting '%s': at most %d settings per episode", assignment,
             CFS_EPISODE_MAX_SETTINGS);
    return -1;
  }
  if (strlen(assignment) >= CFS_EPISODE_SETTING_LEN) {
    snprintf(err, errlen, "episode setting '%.40s...': too long", assignment);
    return -1;
  }
  snprintf(e->settings[e->n_settings++], CFS_EPISODE_SETTING_LEN, "%s", assignment);
  return 0;
}

int cfs_episode_key_allowed(const char *key) {
  static const char *const run_keys[] = {"run.start_x", "run.start_y", "run.start_z",
                                         "run.spacing_m", NULL};
  if (strncmp(key, "run.", 4) == 0 || strcmp(key, "trajectory.rows") == 0) {
    for (int i = 0; run_keys[i]; i++)
      if (strcmp(key, run_keys[i]) == 0) return 1;
    return 0;
  }
  if (strcmp(key, "object") == 0 || strcmp(key, "name") == 0) return 0;
  /* rates fix the base clock and every topic's period for the whole run */
  return strstr(key, "rate_hz") == NULL;
}

int cfs_scenario_copy(const cfs_scenario *in, cfs_scenario *out) {
  *out = *in;
  out->entries = NULL;
  out->cap_entries = 0;
  if (in->n_entries) {
    out->entries = malloc(in->n_entries * sizeof *out->entries);
    if (!out->entries) {
      out->n_entries = 0;
      return -1;
    }
    memcpy(out->entries, in->entries, in->n_entries * sizeof *out->entries);
    out->cap_entries = in->n_entries;
  }
  return 0;
}

int cfs_episode_scenario(const cfs_scenario *base, const cfs_episode *e, cfs_scenario *out,
                         char *err, size_t errlen) {
  if (cfs_scenario_copy(base, out) != 0) {
    snprintf(err, errlen, "out of memory");
    return -1;
  }
  for (int i = 0; i < e->n_settings; i++) {
    const char *s = e->settings[i], *eq = strchr(s, '=');
    char key[CFS_SCN_KEYLEN];
    snprintf(key, sizeof key, "%.*s", eq ? (int)(eq - s) : (int)strlen(s), s);
    if (!cfs_episode_key_allowed(key)) {
      snprintf(err, errlen,
               "episode %u setting '%s': '%s' is fixed for the whole run (only model parameters, "
               "run.start_x/y/z and run.spacing_m change between episodes; the seed is its own "
               "option)",
               e->episode, s, key);
      cfs_scenario_free(out);
      return -1;
    }
    if (cfs_scenario_set(out, s, err, errlen) != 0) {
      cfs_scenario_free(out);
      return -1;
    }
  }
  char seed[64];
  snprintf(seed, sizeof seed, "run.seed=%llu", (unsigned long long)e->seed);
  if (cfs_scenario_set(out, seed, err, errlen) != 0) {
    cfs_scenario_free(out);
    return -1;
  }
  return 0;
}
