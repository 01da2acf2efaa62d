/* cfs_episode: what a new episode of a run is (DDS-free).
 *
 * A run is a sequence of episodes. Episode 0 is the scenario as started; a reset ends the
 * current episode after a given tick and starts the next one at tick 0 from the same scenario
 * with another run.seed and a few settings ("physics.mass=0.03", "run.start_z=0.5"). The
 * processes stay; every participant rebuilds its model from the episode's scenario. Settings
 * that would change who takes part, the rates or the vehicles cannot change between episodes. */
#ifndef CFS_EPISODE_H
#define CFS_EPISODE_H

#include <stddef.h>
#include <stdint.h>

#include "cfs_scenario.h"

#define CFS_EPISODE_MAX_SETTINGS 32
#define CFS_EPISODE_SETTING_LEN (CFS_SCN_KEYLEN + CFS_SCN_VALLEN)

typedef struct {
  uint32_t episode; /* the episode to start */
  int64_t end_tick; /* last tick of the episode that ends (-1: it stepped nothing) */
  int finish;       /* 1: the run ends after end_tick, no new episode */
  uint64_t seed;    /* run.seed of the new episode */
  int n_settings;
  char settings[CFS_EPISODE_MAX_SETTINGS][CFS_EPISODE_SETTING_LEN]; /* "key=value" */
} cfs_episode;

/* Add "key=value" to e. Returns 0, or -1 with err (full, too long, not key=value). */
int cfs_episode_add_setting(cfs_episode *e, const char *assignment, char *err, size_t errlen);

/* May this key change between episodes? Run keys other than the start position and the seed,
 * the object and anything naming a rate are fixed for the whole run. */
int cfs_episode_key_allowed(const char *key);

/* out = base + e's settings + run.seed = e->seed (out must be freed with cfs_scenario_free).
 * Refuses a setting whose key may not change, naming it. */
int cfs_episode_scenario(const cfs_scenario *base, const cfs_episode *e, cfs_scenario *out,
                         char *err, size_t errlen);

/* Deep copy of a scenario. Returns 0, or -1 (out of memory). */
int cfs_scenario_copy(const cfs_scenario *in, cfs_scenario *out);

#endif
