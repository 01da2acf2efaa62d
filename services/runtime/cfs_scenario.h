/* cfs_scenario: scenario files (YAML) flattened to dotted parameter keys.
 *
 * A scenario is a YAML mapping. Top-level keys `name`, `description` and `clients` (a list of
 * participant specs, "role" or "role:program") describe the run; every other scalar, at any
 * depth, is a parameter whose key is the dotted path ("physics: {mass: 0.03}" is
 * "physics.mass"). --set key=value overrides a parameter. Each entry remembers where it came
 * from (file:line or --set) so errors point at the source. */
#ifndef CFS_SCENARIO_H
#define CFS_SCENARIO_H

#include <stddef.h>
#include <stdint.h>

#include "cfs_param.h"

#define CFS_SCN_KEYLEN 96
#define CFS_SCN_VALLEN 160
#define CFS_SCN_MAX_CLIENTS 32

typedef struct {
  char key[CFS_SCN_KEYLEN];
  char value[CFS_SCN_VALLEN];
  char where[600]; /* "file:line" or "--set" */
} cfs_scn_entry;

typedef struct cfs_scenario {
  char path[512];
  char name[64];
  cfs_scn_entry *entries;
  size_t n_entries, cap_entries;
  char clients[CFS_SCN_MAX_CLIENTS][96];
  size_t n_clients;
} cfs_scenario;

/* Load a built-in scenario by name (paper/line) or a YAML file by path. */
int cfs_scenario_load(cfs_scenario *sc, const char *name_or_path, char *err, size_t errlen);
/* Parse YAML text; origin names it in errors. On failure sc is left empty (freed). */
int cfs_scenario_parse(cfs_scenario *sc, const char *text, size_t len, const char *origin,
                       char *err, size_t errlen);
void cfs_scenario_free(cfs_scenario *sc);

/* Apply "key=value" (from --set). The key must look like a parameter key. */
int cfs_scenario_set(cfs_scenario *sc, const char *assignment, char *err, size_t errlen);
/* The same, with where naming the source in later errors ("--window" for a program's own option
 * that stands for a parameter) instead of "--set". */
int cfs_scenario_set_at(cfs_scenario *sc, const char *assignment, const char *where, char *err,
                        size_t errlen);
const char *cfs_scenario_get(const cfs_scenario *sc, const char *key);

/* Defaults of t, then every entry of t's section. An entry of the section that t does not
 * define is an error naming its source. */
int cfs_scenario_apply(const cfs_scenario *sc, const cfs_param_table *t, void *params, char *err,
                       size_t errlen);
/* Every entry must belong to one of the tables (unknown keys are errors, not ignored). */
int cfs_scenario_check(const cfs_scenario *sc, const cfs_param_table *const *tables, size_t n,
                       char *err, size_t errlen);

/* Write the scenario back as flat YAML (loadable by cfs_scenario_load). */
int cfs_scenario_write(const cfs_scenario *sc, const char *path, char *err, size_t errlen);
/* Order-independent digest of name, clients and entries: equal scenarios, equal digest. */
uint64_t cfs_scenario_digest(const cfs_scenario *sc);

/* Directory of built-in scenarios (env CFSIM_SCENARIO_DIR overrides the compiled-in path). */
const char *cfs_scenario_dir(void);
/* Names of built-in scenarios, comma-separated, for error messages. */
void cfs_scenario_list_builtin(char *out, size_t outlen);

#endif
