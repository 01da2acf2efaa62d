/* Fuzz harness: a scenario as the launcher takes it in. The input is YAML text; a scenario that
 * parses is checked against every parameter table (unknown keys, number, integer, enum and
 * string errors), loaded as run parameters and turned into a lineup, then resolved and digested.
 * Any outcome other than success or a clear error (a crash, a sanitizer report, a message that
 * is empty) is a bug. */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "cfs_registry.h"
#include "cfs_run.h"
#include "cfs_scenario.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Every failure must say what was wrong. */
static void require_message(const char *step, const char *err) {
  if (err[0] == '\0') {
    fprintf(stderr, "fuzz_scenario: %s failed without a message\n", step);
    abort();
  }
}

static void count_resolved(void *ctx, const char *key, const char *value) {
  if (key == NULL || value == NULL) abort();
  ++*(size_t *)ctx;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  cfs_scenario sc = {0};
  char err[1024] = "";
  if (cfs_scenario_parse(&sc, (const char *)data, size, "fuzz.yaml", err, sizeof err) != 0) {
    require_message("parse", err);
    /* a failed parse leaves the scenario empty */
    if (sc.entries != NULL || sc.n_entries != 0) abort();
    return 0;
  }
  (void)cfs_scenario_digest(&sc);

  /* what the launcher does with a loaded scenario */
  err[0] = '\0';
  cfs_run_params run;
  cfs_lineup lineup;
  if (cfs_registry_check(&sc, err, sizeof err) != 0) {
    require_message("registry check", err);
  } else if (cfs_run_params_load(&sc, &run, err, sizeof err) != 0) {
    require_message("run parameters", err);
  } else if (cfs_lineup_build(&sc, &run, &lineup, err, sizeof err) != 0) {
    require_message("lineup", err);
  } else {
    /* any base rate: the run length in ticks must not overflow */
    if (cfs_run_end_tick(&run, UINT32_MAX) < run.rows) abort();
    size_t n_resolved = 0;
    if (cfs_registry_resolve(&sc, count_resolved, &n_resolved, err, sizeof err) != 0) {
      fprintf(stderr, "fuzz_scenario: resolve failed after a passing check: %s\n", err);
      abort();
    }
  }

  /* every table on its own, as each service applies its section */
  size_t n_tables;
  const cfs_param_table *const *tables = cfs_registry_tables(&n_tables);
  for (size_t i = 0; i < n_tables; i++) {
    void *params = calloc(1, tables[i]->struct_size);
    if (params == NULL) abort();
    err[0] = '\0';
    if (cfs_scenario_apply(&sc, tables[i], params, err, sizeof err) != 0)
      require_message("apply", err);
    free(params);
  }
  cfs_scenario_free(&sc);
  return 0;
}
