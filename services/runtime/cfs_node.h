/* cfs_node: one DDS participant of a cfsim run, and its lockstep lifecycle.
 *
 *   create -> add readers/writers -> register -> wait for Start (config, periods, matching)
 *   -> loop { wait for grant; read inputs by stamp; step; publish; report progress }
 *   -> Stop (exit 0) or Abort (exit non-zero).
 *
 * Inputs are selected by the lockstep rule: a consumer at tick t takes, per vehicle, the sample
 * stamped floor(t/P)*P of a producer of period P, waiting for exactly that stamp. Every wait
 * has a deadline; a lost time-master, an Abort or a timeout ends the wait with an error. */
#ifndef CFS_NODE_H
#define CFS_NODE_H

#include <stddef.h>
#include <stdint.h>

#include <dds/dds.h>

#include "cfs_episode.h"
#include "cfs_plan.h" /* cfs_topic_info: what Start told us about one topic */
#include "cfs_run.h"
#include "cfs_types.h"

typedef struct cfs_node cfs_node;

typedef struct {
  const char *name;          /* unique participant name */
  const char *role;          /* physics, controller, ..., recorder */
  const cfs_run_params *run; /* lease, timeouts, vehicles */
  uint64_t config_digest;    /* digest of the resolved scenario, checked against Start */
  uint64_t type_hash;        /* normally CFS_TYPE_HASH; tests may lie */
} cfs_node_config;

typedef struct {
  char run_id[64];
  uint64_t seed;
  int64_t end_tick;
  uint32_t base_rate_hz;
  int64_t window_ticks;
  int n_topics;
  cfs_topic_info topics[CFS_MAX_TOPICS];
} cfs_start_info;

cfs_node *cfs_node_create(const cfs_node_config *cfg, char *err, size_t errlen);
/* The process's DDS participant (configuration from CYCLONEDDS_URI), or < 0 with err saying why:
 * Cyclone's own reason (e.g. an expired or foreign certificate under --secure) and the
 * configuration used. cfs_node_create and the time-master create theirs with it. */
dds_entity_t cfs_dds_participant(char *err, size_t errlen);
void cfs_node_destroy(cfs_node *n);

/* Endpoints, before cfs_node_join. Return a small index, or -1 with err. A writer's DDS writer
 * exists at once (with its log stream when the run records); a reader's DDS reader is made by
 * cfs_node_ready, on the stream Start chose for it (the topic, a thinned stream, a log stream). */
int cfs_node_add_reader(cfs_node *n, const char *topic, const char *type, char *err, size_t errlen);
/* The rate a task reads an input at (cfs_exec does it for every task port): a reader at 1/k of
 * its producer's rate gets only the samples it reads (a thinned stream). Not set: every sample. */
void cfs_node_set_read_rate(cfs_node *n, int reader, uint32_t rate_hz);
/* The recorder's reader of a topic's log stream: the same samples as the topic (same owner
 * checks, stamps, episodes), batched per progress report of their writer. */
int cfs_node_add_log_reader(cfs_node *n, const char *topic, const char *type, char *err,
                            size_t errlen);
int cfs_node_add_writer(cfs_node *n, const char *topic, const char *type, uint32_t rate_hz,
                        int offset_periods, char *err, size_t errlen);
/* Declare the rate of one task (for the base-rate LCM); 0 = follows the base rate. */
void cfs_node_add_rate(cfs_node *n, uint32_t rate_hz);

/* Publish the registration and wait for Start (checks the config digest). */
int cfs_node_join(cfs_node *n, cfs_start_info *start, char *err, size_t errlen);
/* Wait until every endpoint matched as Start says, then report ready. Readers may still be
 * added between join and ready (the recorder subscribes to what Start lists). */
int cfs_node_ready(cfs_node *n, char *err, size_t errlen);
/* A reader reading "*" (every data topic) declares it with this before join. */
void cfs_node_read_all(cfs_node *n);

/* Period in ticks of the producer of a read topic (known after start). */
int64_t cfs_node_input_period(const cfs_node *n, int reader);

/* Returned by cfs_node_await_grant and cfs_node_read when the time-master resets the run and
 * the step asked for lies after the ending episode's last tick (see the episode functions). */
#define CFS_NODE_RESET 2

/* Block until steps at tick may run (tick <= horizon). Returns 0, 1 when the run stopped
 * (Stop received), CFS_NODE_RESET, or -1 on abort/timeout/lost master with err. Reports
 * progress tick-1... whenever it has to block. */
int cfs_node_await_grant(cfs_node *n, int64_t tick, char *err, size_t errlen);

/* Copy the sample stamped exactly `stamp` for `vehicle` from a reader into out (waiting for it);
 * older samples are dropped. Returns 0 or -1 with err. */
int cfs_node_read(cfs_node *n, int reader, uint32_t vehicle, int64_t stamp, void *out, char *err,
                  size_t errlen);
/* Non-blocking: take whatever has arrived. Returns 1 if the sample is there, 0 if not yet. */
int cfs_node_poll(cfs_node *n, int reader, uint32_t vehicle, int64_t stamp, void *out, char *err,
                  size_t errlen);

/* Queue a sample; cfs_node_flush sends what a writer has queued (the configuration batches
 * writes so one step's samples for all vehicles share packets). A writer whose history is full
 * waits for acknowledgements (at most 10 s): never call it on a DDS callback (Cyclone's receive
 * thread processes those acknowledgements). */
int cfs_node_write(cfs_node *n, int writer, const void *sample, char *err, size_t errlen);
/* The same without ever waiting (safe on a DDS callback): CFS_NODE_WOULD_BLOCK when the
 * history is full; then the same sample must be written again (try or not) before any other
 * on that writer. 0, or -1 with err. */
#define CFS_NODE_WOULD_BLOCK 3
int cfs_node_try_write(cfs_node *n, int writer, const void *sample, char *err, size_t errlen);
int cfs_node_flush(cfs_node *n, int writer, char *err, size_t errlen);

/* Every step with tick <= tick is done. Published lazily (when blocking, or every few ticks). */
int cfs_node_progress(cfs_node *n, int64_t tick, char *err, size_t errlen);

/* Event-driven stepping: fn(arg) is called from DDS's receive thread whenever data, a grant,
 * a reset, Stop, Abort or a liveliness change of the master arrives. It must only signal the
 * participant's stepping thread, never call DDS or wait for anything that thread holds while
 * it writes: a write may wait for acknowledgements, which only that receive thread processes. */
int cfs_node_set_data_listener(cfs_node *n, void (*fn)(void *arg), void *arg, char *err,
                               size_t errlen);
/* Remove the listener; after it returns no callback runs. */
void cfs_node_detach_listener(cfs_node *n);
/* Take pending grants, Stop and Abort (never data). */
void cfs_node_drain_control(cfs_node *n);
int64_t cfs_node_horizon(const cfs_node *n);
int cfs_node_stopped(const cfs_node *n);
/* A participant blocked this long on an input reports its exact progress (s). */
#define CFS_BLOCKED_REPORT_S 0.3
/* The tick whose inputs are being read (for that report). */
void cfs_node_stepping(cfs_node *n, int64_t tick);
/* A waiting participant repeats its progress this often (s): the time-master's watchdog then
 * tells it, alive and waiting, from the participant that is stuck and reports nothing. */
#define CFS_WAITING_REPORT_S 1.0
/* Publish progress now unless already reported within CFS_WAITING_REPORT_S (the event-driven
 * loop's "I must wait"). */
int cfs_node_report_blocked(cfs_node *n, int64_t done_tick, char *err, size_t errlen);

/* ---- episodes (see Reset and EpisodeRequest in cfsim.idl) ----
 * When await_grant or read returns CFS_NODE_RESET, every step through the ending episode's
 * last tick is done: call cfs_node_reset_quiesce (writes this participant's end-of-episode
 * markers, waits for those of all its inputs, drops every sample held); rebuild the model for
 * the new episode; call cfs_node_reset_done; step again from tick 0 (await_grant waits for the
 * new episode's first grant). */
const cfs_episode *cfs_node_reset_pending(const cfs_node *n); /* NULL: none */
uint64_t cfs_node_reset_digest(const cfs_node *n); /* scenario digest of the new episode */
uint32_t cfs_node_episode(const cfs_node *n);
/* After a request: wait until the time-master announces the reset (0), the run stopped (1), or
 * -1 with err. */
int cfs_node_await_reset(cfs_node *n, char *err, size_t errlen);
/* 0: rebuild now; 1: the run stopped instead (it finished after that tick); -1 with err. */
int cfs_node_reset_quiesce(cfs_node *n, char *err, size_t errlen);
int cfs_node_reset_done(cfs_node *n, char *err, size_t errlen);
/* The agnostic client asks for episodes: enable before join, then request. */
int cfs_node_enable_episode_requests(cfs_node *n, char *err, size_t errlen);
int cfs_node_request_episode(cfs_node *n, const cfs_episode *e, char *err, size_t errlen);

/* The run's end: why we stopped, for messages. */
const char *cfs_node_stop_reason(const cfs_node *n);
/* Set when the time-master aborted the run; the Abort's text. */
int cfs_node_aborted(const cfs_node *n, char *why, size_t whylen);

#endif
