/* cfs_core: the one executor core, "step every task due at a tick, in data order", shared by
 * every driver: DDS lockstep with a waitset (cfs_exec.c), DDS event-driven from the listener
 * (cfs_exec.c) and every participant in one process (cfs_fused.c, also stepped piecewise by
 * the vector environment).
 *
 * The core owns the tasks' schedule (period, next tick), their output buffers and the output
 * checks; a driver says how an input is read and an output published (cfs_core_io). A read or
 * write that cannot complete now returns a non-zero code: the core stops there and returns
 * that code, and the next cfs_core_step at the same tick goes on from that very read or write
 * (a step never runs twice, a publish is never repeated). So the DDS callback, which must never
 * wait, can stop at a full writer history and leave the rest to the stepping thread. */
#ifndef CFS_CORE_H
#define CFS_CORE_H

#include <stddef.h>
#include <stdint.h>

#include "cfs_participant.h"
#include "cfs_types.h"

/* Returned by a driver's read when the input is not there yet (the core stops, resumable). */
#define CFS_CORE_LATER 100
/* Returned by cfs_core_step when it reached stop_task (which did not run). */
#define CFS_CORE_STOPPED 101

typedef struct {
  cfs_participant *p;
  const cfs_task *t;
  int64_t period; /* ticks */
  int64_t next;   /* tick of its next step */
  double dt_s;
  const cfs_type_info *in_type[CFS_MAX_TASK_PORTS], *out_type[CFS_MAX_TASK_PORTS];
  int in_port[CFS_MAX_TASK_PORTS], out_port[CFS_MAX_TASK_PORTS]; /* the driver's handles */
  /* inputs of the step: the driver points in[i] at n_vehicles samples (its own, or in_buf[i]) */
  const void *in[CFS_MAX_TASK_PORTS];
  void *in_buf[CFS_MAX_TASK_PORTS], *out[CFS_MAX_TASK_PORTS]; /* n_vehicles samples each */
} cfs_core_task;

typedef struct {
  /* Points ct->in[i] at input i's samples for the step at tick: 0, CFS_CORE_LATER, or any
   * other code to stop with (the core returns it; -1 with err for an error). */
  int (*read)(void *drv, cfs_core_task *ct, int i, int64_t tick, char *err, size_t errlen);
  /* Publishes ct->out[o] (n_vehicles samples) stamped stamp: 0, or a code to stop with; the
   * next call for this task goes on with output o. */
  int (*write)(void *drv, cfs_core_task *ct, int o, int64_t stamp, char *err, size_t errlen);
} cfs_core_io;

typedef struct {
  int n_vehicles;
  int n_tasks;
  cfs_core_task *tasks; /* in declaration order: participant by participant */
  int *order;           /* data order: indices into tasks */
  int publishing;       /* task whose step ran but whose outputs are not all out (-1: none) */
  int publish_out;      /* its next output to publish */
  int64_t publish_tick;
  int64_t steps; /* steps completed (step and every output published) */
} cfs_core;

/* The tasks of parts[0..n_parts) with n_vehicles samples per port. Data order within a tick: a
 * task that writes a topic with offset 0 runs before the tasks that read it, tasks of one
 * participant keep their declared order (a cycle is refused). parts must outlive the core (a
 * participant rebuilt in place keeps its tasks' shape). 0, or -1 with err. */
int cfs_core_init(cfs_core *c, cfs_participant *parts, int n_parts, int n_vehicles, char *err,
                  size_t errlen);
void cfs_core_free(cfs_core *c);

/* The core's index of task k of participant p, or -1. */
int cfs_core_task_index(const cfs_core *c, const cfs_participant *p, int k);

/* From tick 0 at base_rate_hz: every task's period and next step at 0, nothing pending.
 * base_rate_hz is a plan's (cfs_plan_make over these tasks, or the time-master's Start, which
 * cfs_node_join holds against the rates the participant registered): every task rate divides
 * it. The plan owns that rule and its refusal, naming the participant; the core does not
 * check it again. */
void cfs_core_start(cfs_core *c, uint32_t base_rate_hz);

/* The tick-0 samples of outputs one period ahead (each task's initial), published through io.
 * 0, or the write's code / -1 with err. */
int cfs_core_initial(cfs_core *c, const cfs_core_io *io, void *drv, char *err, size_t errlen);

/* The tick of the next step due (the earliest task's next), or INT64_MAX without tasks. */
int64_t cfs_core_next_tick(const cfs_core *c);

/* Runs, in data order, every task due at tick that has not run yet (first finishing a publish
 * left pending). stop_task (-1: none): stops before that task if it is due, CFS_CORE_STOPPED.
 * 0: every task due at tick ran; otherwise the code of the read or write that stopped it, or
 * -1 with err (a step failed or wrote an invalid value). */
int cfs_core_step(cfs_core *c, int64_t tick, int stop_task, const cfs_core_io *io, void *drv,
                  char *err, size_t errlen);

/* Finishes only a publish left pending (if any): 0, or the write's code. */
int cfs_core_finish_publish(cfs_core *c, const cfs_core_io *io, void *drv, char *err,
                            size_t errlen);

#endif
