/* cfsim-sdk-probe: a minimal participant for the registration checks; its --name picks what it
 * declares:
 *   steady   240 Hz, writes steady_out
 *   rate239  239 Hz, reads steady_out, writes rate239_out (base clock LCM 57360 Hz: accepted)
 *   oddrate  999983 Hz, writes oddrate_out (no base clock of at most 1 MHz: refused)
 *   orphan   100 Hz, reads wind, which nobody writes (refused) */
#include <stdio.h>
#include <string.h>

#include "cfs_participant.h"
#include "cfsim.h"

static int probe_step(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                      char *err, size_t errlen) {
  (void)self, (void)in, (void)err, (void)errlen;
  cfsim_Scalar *o = out[0];
  for (int v = 0; v < ctx->n_vehicles; v++) {
    memset(&o[v], 0, sizeof o[v]);
    o[v].value[0] = (double)ctx->index;
  }
  return 0;
}

static int probe_create(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run,
                        char *err, size_t errlen) {
  (void)sc, (void)run;
  static const struct {
    const char *name, *reads, *writes;
    uint32_t rate_hz;
  } probes[] = {{"steady", NULL, "steady_out", 240},
                {"rate239", "steady_out", "rate239_out", 239},
                {"oddrate", NULL, "oddrate_out", 999983},
                {"orphan", "wind", "orphan_out", 100}};
  for (size_t i = 0; i < sizeof probes / sizeof probes[0]; i++) {
    if (strcmp(p->name, probes[i].name) != 0) continue;
    p->n_tasks = 1;
    p->tasks[0] = (cfs_task){.name = probes[i].name,
                             .rate_hz = probes[i].rate_hz,
                             .n_in = probes[i].reads ? 1 : 0,
                             .in = {{probes[i].reads, "Scalar", 0}},
                             .n_out = 1,
                             .out = {{probes[i].writes, "Scalar", 0}},
                             .step = probe_step};
    return 0;
  }
  snprintf(err, errlen, "unknown probe '%s' (steady, rate239, oddrate, orphan)", p->name);
  return -1;
}

static const cfs_service probe_service = {NULL, NULL, 0, probe_create};

int main(int argc, char **argv) {
  return cfs_service_main(argc, argv, &probe_service);
}
