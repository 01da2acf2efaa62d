/* A toy block, written as a new block is: a pure model function, its parameter table, a create
 * per profile, and one registry line (TOY_REGISTRY below, which a real block adds to
 * services/runtime/cfs_service_registry.h instead). Nothing else names it: its cfs_service
 * comes from the line, as the built-in services' do. The toy reads the vehicles' state and
 * writes toy.gain times their height. */
#include "toy_service.h"

#include <stdlib.h>
#include <string.h>

#include "cfsim.h"

/* ---- model (pure) -------------------------------------------------------------------------- */

typedef struct {
  double rate_hz;
  double gain;
} toy_params;

static const cfs_param_def toy_defs[] = {
    CFS_PARAM_D(toy_params, rate_hz, "toy.rate_hz", 48, (1, 1000), "rate of the toy's step, Hz"),
    CFS_PARAM_D(toy_params, gain, "toy.gain", 2.5, (-100, 100), "the toy writes gain x height"),
};
const cfs_param_table toy_param_table = {"toy", toy_defs, sizeof toy_defs / sizeof toy_defs[0],
                                         sizeof(toy_params)};

static double toy_scaled_height(const toy_params *p, double height_m) {
  return p->gain * height_m;
}

/* ---- adapter --------------------------------------------------------------------------------- */

static int toy_step(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                    char *err, size_t errlen) {
  (void)err, (void)errlen;
  const toy_params *p = self;
  const cfsim_State *state = in[0];
  cfsim_Scalar *o = out[0];
  for (int v = 0; v < ctx->n_vehicles; v++) {
    memset(&o[v], 0, sizeof o[v]);
    o[v].value[0] = toy_scaled_height(p, state[v].pos_m[2]);
    o[v].value[1] = (double)ctx->index;
  }
  return 0;
}

static int toy_create(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run,
                      char *err, size_t errlen) {
  (void)run;
  toy_params *params = calloc(1, sizeof *params);
  if (!params) return cfs_service_oom(err, errlen);
  p->self = params;
  p->destroy = free;
  if (cfs_scenario_apply(sc, &toy_param_table, params, err, errlen) != 0) return -1;
  uint32_t rate;
  if (cfs_service_rate(params->rate_hz, "toy.rate_hz", &rate, err, errlen) != 0) return -1;
  p->n_tasks = 1;
  p->tasks[0] = (cfs_task){.name = "scale",
                           .rate_hz = rate,
                           .n_in = 1,
                           .in = {{"state", "State", 0}},
                           .n_out = 1,
                           .out = {{"toy_height", "Scalar", 0}},
                           .step = toy_step};
  return 0;
}

/* ---- the registry line ----------------------------------------------------------------------- */

#define TOY_REGISTRY(X) X(toy, CFS_IN_NONE, replaceable, (toy_create, toy_create), toy)
TOY_REGISTRY(CFS_SERVICE_DEFINE)
