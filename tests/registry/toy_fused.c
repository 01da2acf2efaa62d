/* toy-fused SCENARIO LOG: the run of SCENARIO (whose clients include the toy as "toy:PROGRAM")
 * with every participant in this process, the built-in ones found in the registry
 * (cfs_service_find) and the toy from its own registry line, as `cfsim-launch --fused` runs
 * the built-in ones. The log must equal the distributed run's, byte for byte. */
#include <stdio.h>
#include <string.h>

#include "cfs_fused.h"
#include "cfs_run.h"
#include "cfs_scenario.h"
#include "toy_service.h"

int main(int argc, char **argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: toy-fused SCENARIO LOG\n");
    return CFS_EXIT_USAGE;
  }
  cfs_scenario sc;
  cfs_run_params run;
  cfs_lineup lineup;
  char err[1024];
  if (cfs_scenario_load(&sc, argv[1], err, sizeof err) != 0) {
    fprintf(stderr, "toy-fused: %s\n", err);
    return CFS_EXIT_USAGE;
  }
  int rc = CFS_EXIT_USAGE, n = 0;
  cfs_participant parts[CFS_MAX_LINEUP];
  memset(parts, 0, sizeof parts);
  if (cfs_run_params_load(&sc, &run, err, sizeof err) != 0 ||
      cfs_lineup_build(&sc, &run, &lineup, err, sizeof err) != 0)
    goto out;
  for (int i = 0; i < lineup.n; i++) {
    const cfs_lineup_entry *e = &lineup.e[i];
    if (strcmp(e->role, "recorder") == 0) continue;
    const cfs_service *svc =
        strcmp(e->role, toy_service.role) == 0 ? &toy_service : cfs_service_find(e->role);
    if (!svc) {
      snprintf(err, sizeof err, "participant '%s': no service of role '%s'", e->name, e->role);
      goto out;
    }
    cfs_participant *p = &parts[n++];
    snprintf(p->name, sizeof p->name, "%s", e->name);
    snprintf(p->role, sizeof p->role, "%s", e->role);
    if (svc->create(p, &sc, &run, err, sizeof err) != 0) goto out;
  }
  cfs_fused_result res = {0};
  rc = cfs_exec_fused(parts, n, &sc, &run, &lineup, argv[2], &res, err, sizeof err) == 0
           ? CFS_EXIT_OK
           : CFS_EXIT_ERROR;
out:
  if (rc != CFS_EXIT_OK) fprintf(stderr, "toy-fused: %s\n", err);
  for (int i = 0; i < n; i++)
    cfs_participant_destroy(&parts[i]);
  cfs_scenario_free(&sc);
  return rc;
}
