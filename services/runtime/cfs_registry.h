/* cfs_registry: every parameter table of cfsim, so the launcher and the time-master can refuse
 * an unknown key anywhere in a scenario (a service checks only its own sections). */
#ifndef CFS_REGISTRY_H
#define CFS_REGISTRY_H

#include <stddef.h>

#include "cfs_episode.h"
#include "cfs_scenario.h"

const cfs_param_table *const *cfs_registry_tables(size_t *n);
/* 0 if every scenario key is known and every value parses; else -1 with "where: what". */
int cfs_registry_check(const cfs_scenario *sc, char *err, size_t errlen);
/* Resolved value of every parameter of every table, "key" -> "value" text, in table order.
 * Calls fn for each. */
int cfs_registry_resolve(const cfs_scenario *sc,
                         void (*fn)(void *ctx, const char *key, const char *value), void *ctx,
                         char *err, size_t errlen);

/* The scenario of episode e (cfs_episode_scenario) checked like a whole scenario; its digest
 * into *digest (may be NULL). 0, or -1 with the reason. */
int cfs_registry_check_episode(const cfs_scenario *base, const cfs_episode *e, uint64_t *digest,
                               char *err, size_t errlen);

#endif
