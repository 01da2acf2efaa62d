#include "cfs_registry.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfs_run.h"
#include "cfs_service_registry.h"
#include "cfs_test_params.h"
#include "crtp_params.h"

/* Tables no service of the registry reads: the run's own (every participant reads it), the
 * Crazyflie bridge's (cfsim-crtp, object crazyflie) and the synthetic test participants'. */
static const cfs_param_table *const other_tables[] = {&cfs_run_param_table, &crtp_param_table,
                                                      &cfs_test_param_table};

/* Every table each service reads, as the registry lists them (duplicates included). */
#define SERVICE_TABLES(role, objects, flag, creates, ...) CFS_EACH(CFS_TABLE_ADDRESS, __VA_ARGS__)
#define DECLARE_TABLES(role, objects, flag, creates, ...) CFS_EACH(CFS_TABLE_DECLARE, __VA_ARGS__)
CFS_SERVICE_REGISTRY(DECLARE_TABLES)
static const cfs_param_table *const service_tables[] = {CFS_SERVICE_REGISTRY(SERVICE_TABLES)};
#undef SERVICE_TABLES
#undef DECLARE_TABLES

/* The order of the parameters in a log's header (cfs_runlog.c) is the order of the tables
 * here: logs recorded before the registry existed keep their bytes only if these sections
 * keep these places. A section not named here (one added since) follows them, in registry
 * order. The list orders; it does not decide which tables exist. */
static const char *const log_order[] = {"run",           "physics",    "controller", "sensors",
                                        "estimator",     "trajectory", "ode",        "test",
                                        "fw_controller", "fw_sensors", "fw_motor",   "fw_position",
                                        "fw_trajectory", "crtp",       "fw_mahony"};

enum {
  N_CANDIDATES = sizeof other_tables / sizeof other_tables[0] +
                 sizeof service_tables / sizeof service_tables[0]
};
static const cfs_param_table *all_tables[N_CANDIDATES];
static size_t n_all_tables;
static pthread_once_t all_tables_once = PTHREAD_ONCE_INIT;

static size_t log_rank(const cfs_param_table *t) {
  size_t n = sizeof log_order / sizeof log_order[0];
  for (size_t i = 0; i < n; i++)
    if (strcmp(log_order[i], t->section) == 0) return i;
  return n;
}

static void add_table(const cfs_param_table *t) {
  for (size_t i = 0; i < n_all_tables; i++)
    if (all_tables[i] == t) return;
  all_tables[n_all_tables++] = t;
}

static void collect_tables(void) {
  for (size_t i = 0; i < sizeof other_tables / sizeof other_tables[0]; i++)
    add_table(other_tables[i]);
  for (size_t i = 0; i < sizeof service_tables / sizeof service_tables[0]; i++)
    add_table(service_tables[i]);
  /* a stable insertion sort by log rank: unranked tables keep registry order */
  for (size_t i = 1; i < n_all_tables; i++) {
    const cfs_param_table *t = all_tables[i];
    size_t j = i;
    for (; j > 0 && log_rank(all_tables[j - 1]) > log_rank(t); j--)
      all_tables[j] = all_tables[j - 1];
    all_tables[j] = t;
  }
}

const cfs_param_table *const *cfs_registry_tables(size_t *n) {
  pthread_once(&all_tables_once, collect_tables);
  *n = n_all_tables;
  return all_tables;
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
