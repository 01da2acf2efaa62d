#include "cfs_registry.h"

#include <stdio.h>
#include <stdlib.h>

#include "cfs_registry_tables.h"
#include "cfs_run.h"

const cfs_param_table *const *cfs_registry_tables(size_t *n) {
  *n = sizeof cfs_registry_all / sizeof cfs_registry_all[0];
  return cfs_registry_all;
}

int cfs_registry_check(const cfs_scenario *sc, char *err, size_t errlen) {
  size_t n;
  const cfs_param_table *const *t = cfs_registry_tables(&n);
  if (cfs_scenario_check(sc, t, n, err, errlen) != 0) return -1;
  for (size_t i = 0; i < n; i++) {
    void *p = calloc(1, t[i]->struct_size);
    if (!p) {
      snprintf(err, errlen, "out of memory");
      return -1;
    }
    int rc = cfs_scenario_apply(sc, t[i], p, err, errlen);
    free(p);
    if (rc != 0) return -1;
  }
  return 0;
}

int cfs_registry_resolve(const cfs_scenario *sc,
                         void (*fn)(void *ctx, const char *key, const char *value), void *ctx,
                         char *err, size_t errlen) {
  size_t n;
  const cfs_param_table *const *t = cfs_registry_tables(&n);
  for (size_t i = 0; i < n; i++) {
    void *p = calloc(1, t[i]->struct_size);
    if (!p) {
      snprintf(err, errlen, "out of memory");
      return -1;
    }
    if (cfs_scenario_apply(sc, t[i], p, err, errlen) != 0) {
      free(p);
      return -1;
    }
    for (size_t k = 0; k < t[i]->n_defs; k++) {
      char value[CFS_SCN_VALLEN];
      cfs_params_format(&t[i]->defs[k], p, value, sizeof value);
      fn(ctx, t[i]->defs[k].key, value);
    }
    free(p);
  }
  return 0;
}

int cfs_registry_check_episode(const cfs_scenario *base, const cfs_episode *e, uint64_t *digest,
                               char *err, size_t errlen) {
  cfs_scenario sc;
  if (cfs_episode_scenario(base, e, &sc, err, errlen) != 0) return -1;
  int rc = cfs_registry_check(&sc, err, errlen);
  if (digest) *digest = cfs_scenario_digest(&sc);
  cfs_scenario_free(&sc);
  return rc;
}
