/* cfs_participant: a participant as tasks over stamped topics, independent of transport.
 *
 * A task has a rate, input topics and output topics. At each of its ticks the executor hands
 * it, per input, the samples (one per vehicle) selected by the lockstep rule, calls step, and
 * publishes what it wrote. An output with offset_periods = 1 is stamped one period ahead (a
 * physics step at t produces the state at t + P); its sample at tick 0 comes from `initial`.
 *
 * The same participants run distributed (cfs_exec_dds: one process, DDS) or fused
 * (cfs_exec_fused: all in one process, no DDS) with identical results. */
#ifndef CFS_PARTICIPANT_H
#define CFS_PARTICIPANT_H

#include <stddef.h>
#include <stdint.h>

#include "cfs_run.h"
#include "cfs_scenario.h"

#define CFS_MAX_TASK_PORTS 8
#define CFS_MAX_TASKS 4

typedef struct {
  int64_t tick;   /* base tick of this step */
  int64_t index;  /* step number of this task: tick / period */
  double dt_s;    /* task period, s */
  int n_vehicles; /* samples per port: vehicles 0..n-1 */
  void *task_ctx; /* the task's own context pointer (cfs_task.task_ctx) */
} cfs_step_ctx;

/* self: the participant's self. ctx->task_ctx: the stepped task's task_ctx, so one function can
 * serve several tasks (the gateway forwards every task of a service with one). in[i]:
 * n_vehicles samples of input i. out[o]: n_vehicles samples to fill (vehicle and tick are
 * stamped by the executor). Returns 0, or -1 with err. */
typedef int (*cfs_step_fn)(void *self, const cfs_step_ctx *ctx, const void *const *in,
                           void *const *out, char *err, size_t errlen);

typedef struct {
  const char *topic;
  const char *type;   /* IDL type name: State, Imu, Attitude, Setpoint, Motors, Scalar */
  int offset_periods; /* outputs: 0 or 1 */
} cfs_port;

typedef struct {
  const char *name;
  uint32_t rate_hz;
  int n_in;
  cfs_port in[CFS_MAX_TASK_PORTS];
  int n_out;
  cfs_port out[CFS_MAX_TASK_PORTS];
  cfs_step_fn step;
  /* Fills, at tick 0, the outputs with offset_periods > 0 (others are NULL in out). */
  cfs_step_fn initial;
  void *task_ctx; /* handed to step and initial as cfs_step_ctx.task_ctx (NULL: unused) */
} cfs_task;

typedef struct {
  char name[64];
  char role[32];
  int n_tasks;
  cfs_task tasks[CFS_MAX_TASKS];
  void *self;
  void (*destroy)(void *self);
  /* Set by the caller before create: only the task table is wanted, the tasks are never stepped
   * (cfsim-gateway: the model runs on the device). create may then leave its model unbuilt
   * (physics: no Bullet world); destroy must still work. */
  int tasks_only;
} cfs_participant;

/* A service: what a cfsim-<role> executable runs. create builds the participant from the
 * scenario; it reads its parameters from its own tables. */
typedef struct {
  const char *role;
  const cfs_param_table *const *tables; /* parameter tables the service reads */
  size_t n_tables;
  int (*create)(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run, char *err,
                size_t errlen);
} cfs_service;

void cfs_participant_destroy(cfs_participant *p);

/* Every value a step (or initial) wrote to its outputs (out[o] NULL: not written) is finite
 * and in its field's range: a model that produced a NaN or an Inf is named where it happened,
 * with the field and the tick and how many values are bad, before anything is sent (its
 * consumers would otherwise be the ones to abort). 0, or -1 with err. */
int cfs_task_check_outputs(const cfs_participant *p, const cfs_task *t, void *const *out,
                           int n_vehicles, int64_t tick, char *err, size_t errlen);

/* How a participant is built again for a new episode: the service and the scenario it was
 * first built from (the episode's settings are applied to a copy). */
typedef struct {
  const cfs_service *svc;
  const cfs_scenario *scenario;
} cfs_rebuild;

/* Run one participant over DDS until Stop (CFS_EXIT_OK) or abort/error (non-zero). rebuild may
 * be NULL for a participant that cannot take part in episodes (a reset then fails, named). */
int cfs_exec_dds(cfs_participant *p, const cfs_run_params *run, uint64_t config_digest,
                 uint64_t type_hash, const cfs_rebuild *rebuild);

/* The common main of every service executable: parses --scenario, --set, --name, builds the
 * participant and runs it distributed. */
int cfs_service_main(int argc, char **argv, const cfs_service *svc);

#endif
