/* cfsim-testchain: one participant of the synthetic multi-rate test chain (chain_model.h); its
 * --name (chain_a, chain_b, chain_c or chain_d) picks the link. Option test.hang_at_tick makes
 * the participant named test.hang_name stop progressing there (a stalled participant). */
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "cfs_participant.h"
#include "cfs_test_params.h"
#include "chain_model.h"
#include "cfsim.h"

typedef struct {
  cfs_test_params p;
  int hang;
  double a;
} chain;

static void maybe_hang(const chain *c, int64_t tick) {
  if (c->hang && tick >= c->p.hang_at_tick)
    for (;;)
      pause(); /* alive for DDS, dead for progress */
}

static int a_initial(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                     char *err, size_t errlen) {
  (void)self, (void)ctx, (void)in, (void)err, (void)errlen;
  cfsim_Scalar *o = out[0];
  for (int v = 0; v < ctx->n_vehicles; v++)
    memset(&o[v], 0, sizeof o[v]);
  return 0;
}

static int a_step(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                  char *err, size_t errlen) {
  (void)err, (void)errlen;
  chain *c = self;
  maybe_hang(c, ctx->tick);
  const cfsim_Scalar *d = in[0];
  cfsim_Scalar *o = out[0];
  c->a = chain_a_next(c->a, d[0].value[0], c->p.gain, c->p.bias);
  memset(o, 0, sizeof *o);
  o->value[0] = c->a;
  return 0;
}

static int b_step(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                  char *err, size_t errlen) {
  (void)err, (void)errlen;
  maybe_hang(self, ctx->tick);
  const cfsim_Scalar *a = in[0];
  cfsim_Scalar *o = out[0];
  memset(o, 0, sizeof *o);
  o->value[0] = chain_b(a[0].value[0], ctx->index);
  o->value[1] = (double)ctx->index;
  return 0;
}

static int c_step(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                  char *err, size_t errlen) {
  (void)err, (void)errlen;
  maybe_hang(self, ctx->tick);
  const cfsim_Scalar *b = in[0], *a = in[1];
  cfsim_Scalar *o = out[0];
  memset(o, 0, sizeof *o);
  o->value[0] = chain_c(b[0].value[0], a[0].value[0]);
  return 0;
}

static int d_step(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                  char *err, size_t errlen) {
  (void)err, (void)errlen;
  maybe_hang(self, ctx->tick);
  const cfsim_Scalar *c = in[0];
  cfsim_Scalar *o = out[0];
  memset(o, 0, sizeof *o);
  o->value[0] = chain_d(c[0].value[0]);
  return 0;
}

static chain the_chain;

static int create(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run, char *err,
                  size_t errlen) {
  (void)run;
  chain *c = &the_chain;
  if (cfs_scenario_apply(sc, &cfs_test_param_table, &c->p, err, errlen) != 0) return -1;
  const char *hang = cfs_scenario_get(sc, "test.hang_name");
  c->hang = c->p.hang_at_tick >= 0 && hang && strcmp(hang, p->name) == 0;
  p->self = c;
  p->n_tasks = 1;
  cfs_task *t = &p->tasks[0];
  t->name = p->name;
  if (strcmp(p->name, "chain_a") == 0) {
    *t = (cfs_task){
        "a",    240,       1,   {{"chain_d", "Scalar", 0}}, 1, {{"chain_a", "Scalar", 1}},
        a_step, a_initial, NULL};
  } else if (strcmp(p->name, "chain_b") == 0) {
    *t = (cfs_task){"b",    100,  1,   {{"chain_a", "Scalar", 0}}, 1, {{"chain_b", "Scalar", 0}},
                    b_step, NULL, NULL};
  } else if (strcmp(p->name, "chain_c") == 0) {
    *t = (cfs_task){"c",    48,
                    2,      {{"chain_b", "Scalar", 0}, {"chain_a", "Scalar", 0}},
                    1,      {{"chain_c", "Scalar", 0}},
                    c_step, NULL,
                    NULL};
  } else if (strcmp(p->name, "chain_d") == 0) {
    *t = (cfs_task){"d",    50,   1,   {{"chain_c", "Scalar", 0}}, 1, {{"chain_d", "Scalar", 0}},
                    d_step, NULL, NULL};
  } else {
    snprintf(err, errlen, "unknown chain link '%s' (chain_a, chain_b, chain_c, chain_d)", p->name);
    return -1;
  }
  return 0;
}

static const cfs_param_table *const tables[] = {&cfs_test_param_table};
static const cfs_service service = {NULL, tables, 1, create};

int main(int argc, char **argv) {
  return cfs_service_main(argc, argv, &service);
}
