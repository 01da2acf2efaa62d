/* cfs_exec: run a participant's tasks in lockstep over DDS, and the common service main. */
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cfs_build.h"
#include "cfs_cli.h"
#include "cfs_core.h"
#include "cfs_registry.h"
#include "cfs_node.h"
#include "cfs_participant.h"
#include "cfs_sched.h"
#include "cfs_time.h"

void cfs_participant_destroy(cfs_participant *p) {
  if (p->destroy && p->self) p->destroy(p->self);
  p->self = NULL;
}

static int find_reader(cfs_node *node, const char **topics, int *n_topics, int *indices,
                       const cfs_port *port, char *err, size_t errlen) {
  for (int i = 0; i < *n_topics; i++)
    if (strcmp(topics[i], port->topic) == 0) return indices[i];
  int r = cfs_node_add_reader(node, port->topic, port->type, err, errlen);
  if (r < 0) return -1;
  topics[*n_topics] = port->topic;
  indices[(*n_topics)++] = r;
  return r;
}

/* ---- the DDS side of both drivers: reads and writes of the core's tasks ------------------- */

typedef struct {
  cfs_node *node;
  int n_vehicles;
  int poll;           /* reads never wait (listener): CFS_CORE_LATER when a sample is not there */
  int may_block;      /* writes may wait for acknowledgements (never on the DDS callback) */
  int resume_vehicle; /* a write that would have waited: the vehicle it goes on with */
} dds_drv;

/* Every vehicle's sample of input i: 0, CFS_CORE_LATER (poll), CFS_NODE_RESET (waiting read:
 * the time-master resets the run), -1. */
static int node_read(void *drv, cfs_core_task *ct, int i, int64_t tick, char *err, size_t errlen) {
  dds_drv *d = drv;
  int reader = ct->in_port[i];
  int64_t stamp = cfs_expected_stamp(tick, cfs_node_input_period(d->node, reader));
  for (int v = 0; v < d->n_vehicles; v++) {
    void *dst = (char *)ct->in_buf[i] + (size_t)v * ct->in_type[i]->size;
    if (d->poll) {
      int got = cfs_node_poll(d->node, reader, (uint32_t)v, stamp, dst, err, errlen);
      if (got < 0) return -1;
      if (got == 0) return CFS_CORE_LATER; /* the next arrival steps again */
    } else {
      int got = cfs_node_read(d->node, reader, (uint32_t)v, stamp, dst, err, errlen);
      if (got == CFS_NODE_RESET) return got;
      if (got != 0) return -1;
    }
  }
  return 0;
}

/* Output o for every vehicle, from resume_vehicle on, then the flush: 0, CFS_NODE_WOULD_BLOCK
 * (a full history and may_block 0: the stepping thread goes on), -1. */
static int node_write(void *drv, cfs_core_task *ct, int o, int64_t stamp, char *err,
                      size_t errlen) {
  dds_drv *d = drv;
  int writer = ct->out_port[o];
  for (int v = d->resume_vehicle; v < d->n_vehicles; v++) {
    void *s = (char *)ct->out[o] + (size_t)v * ct->out_type[o]->size;
    cfs_sample_stamp(ct->out_type[o], s, (uint32_t)v, stamp); /* again on a retry: the same */
    int rc = d->may_block ? cfs_node_write(d->node, writer, s, err, errlen)
                          : cfs_node_try_write(d->node, writer, s, err, errlen);
    if (rc == CFS_NODE_WOULD_BLOCK) {
      d->resume_vehicle = v;
      return rc;
    }
    if (rc != 0) return -1;
  }
  d->resume_vehicle = 0;
  return cfs_node_flush(d->node, writer, err, errlen);
}

static const cfs_core_io dds_io = {node_read, node_write};

/* Same tasks, rates and ports: what Start planned still holds. */
static int same_shape(const cfs_participant *a, const cfs_participant *b) {
  if (a->n_tasks != b->n_tasks) return 0;
  for (int k = 0; k < a->n_tasks; k++) {
    const cfs_task *x = &a->tasks[k], *y = &b->tasks[k];
    if (x->rate_hz != y->rate_hz || x->n_in != y->n_in || x->n_out != y->n_out) return 0;
    for (int i = 0; i < x->n_in; i++)
      if (strcmp(x->in[i].topic, y->in[i].topic) != 0) return 0;
    for (int o = 0; o < x->n_out; o++)
      if (strcmp(x->out[o].topic, y->out[o].topic) != 0 ||
          x->out[o].offset_periods != y->out[o].offset_periods)
        return 0;
  }
  return 1;
}

/* The participant for a new episode: built from the episode's scenario like the first one. */
static int rebuild(cfs_participant *p, const cfs_rebuild *rb, const cfs_episode *e, uint64_t digest,
                   char *err, size_t errlen) {
  if (!rb) {
    snprintf(err, errlen, "participant '%s' cannot start a new episode (no rebuild)", p->name);
    return -1;
  }
  cfs_scenario sc;
  if (cfs_episode_scenario(rb->scenario, e, &sc, err, errlen) != 0) return -1;
  int rc = -1;
  cfs_run_params run;
  cfs_participant np;
  memset(&np, 0, sizeof np);
  memcpy(np.name, p->name, sizeof np.name);
  memcpy(np.role, p->role, sizeof np.role);
  if (cfs_scenario_digest(&sc) != digest) {
    snprintf(err, errlen, "episode %u: scenario differs from the time-master's", e->episode);
  } else if (cfs_run_params_load(&sc, &run, err, errlen) == 0 &&
             rb->svc->create(&np, &sc, &run, err, errlen) == 0) {
    if (!same_shape(p, &np)) {
      snprintf(err, errlen, "episode %u: its settings change the tasks, rates or topics of '%s'",
               e->episode, p->name);
      cfs_participant_destroy(&np);
    } else {
      cfs_participant_destroy(p);
      *p = np;
      rc = 0;
    }
  }
  cfs_scenario_free(&sc);
  return rc;
}

/* Between two episodes (cfs_node.h): quiesce, rebuild, then the new episode's first grant and
 * tick-0 samples. 0: step on from tick 0; 1: the run finished instead; -1 with err. */
static int exec_reset(cfs_node *node, cfs_participant *p, cfs_core *core, dds_drv *d,
                      const cfs_start_info *start, const cfs_rebuild *rb, char *err,
                      size_t errlen) {
  int q = cfs_node_reset_quiesce(node, err, errlen);
  if (q != 0) return q;
  if (rebuild(p, rb, cfs_node_reset_pending(node), cfs_node_reset_digest(node), err, errlen) != 0 ||
      cfs_node_reset_done(node, err, errlen) != 0)
    return -1;
  /* nobody may send the new episode's samples before everyone dropped the old ones */
  int g = cfs_node_await_grant(node, 0, err, errlen);
  if (g != 0) return g == 1 ? 1 : -1;
  cfs_core_start(core, start->base_rate_hz);
  d->may_block = 1; /* the stepping thread, with no callback stepping */
  d->resume_vehicle = 0;
  return cfs_core_initial(core, &dds_io, d, err, errlen) == 0 ? 0 : -1;
}

/* The waitset driver (run.exec = waitset): wait for the grant, then step the tick, each read
 * waiting for its sample. */
static int run_tasks(cfs_node *node, cfs_participant *p, cfs_core *core, dds_drv *d,
                     const cfs_start_info *start, const cfs_rebuild *rb, char *err, size_t errlen) {
  for (;;) {
    int64_t tick = cfs_core_next_tick(core);
    int g = cfs_node_await_grant(node, tick > start->end_tick ? start->end_tick + 1 : tick, err,
                                 errlen);
    if (g == CFS_NODE_RESET) {
      int r = exec_reset(node, p, core, d, start, rb, err, errlen);
      if (r != 0) return r < 0 ? -1 : 0;
      continue;
    }
    if (tick > start->end_tick) {
      if (g == 1) return 0; /* every tick done and the Stop came */
      if (g == 0) snprintf(err, errlen, "time-master granted beyond the end tick");
      return -1;
    }
    if (g != 0) return g < 0 ? -1 : 0;
    cfs_node_stepping(node, tick);
    int rc = cfs_core_step(core, tick, -1, &dds_io, d, err, errlen);
    if (rc == CFS_NODE_RESET) continue; /* await_grant starts the reset */
    if (rc != 0) return -1;
    if (cfs_node_progress(node, tick, err, errlen) != 0) return -1;
  }
}

/* ---- event-driven stepping (run.exec = listener) ------------------------------------------
 * The same steps as run_tasks, but never blocking per input: advance() runs every step whose
 * inputs and grant are there, from whichever thread saw data arrive: DDS's receive thread
 * (through the node's listener) or the participant's own stepping thread (the main thread). A
 * try-lock plus a pending flag make sure exactly one thread steps and no arrival is missed.
 *
 * No self-deadlock, by construction: Cyclone's receive thread, which processes the
 * acknowledgements a writer with a full history waits for, never waits for anything there. It
 * only try-locks, and writes with cfs_node_try_write, which never waits; when a history is
 * full, it leaves the rest of the step's publishing (the core keeps where it stopped) to the
 * stepping thread, which may wait for acknowledgements, and returns. */
typedef struct {
  cfs_node *node;
  cfs_participant *p;
  cfs_core *core;
  dds_drv drv; /* poll 1; may_block set by whoever steps (under mu) */
  const cfs_start_info *start;
  pthread_mutex_t mu; /* held by whoever steps: try-locked on the receive thread */
  atomic_int pending;
  atomic_int state;        /* 0 stepping, 1 all ticks done, 2 reset due (main thread), -1 failed */
  atomic_llong steps;      /* the core's steps, for the stall watch (set under mu) */
  pthread_mutex_t wake_mu; /* the stepping thread's sleep; never held across a DDS call */
  pthread_cond_t wake_cv;
  int woken;
  char err[1024];
} event_exec;

static void wake_stepper(event_exec *x) {
  pthread_mutex_lock(&x->wake_mu);
  x->woken = 1;
  pthread_cond_signal(&x->wake_cv);
  pthread_mutex_unlock(&x->wake_mu);
}

/* The stepping thread: sleep up to timeout_s, or until woken. */
static void stepper_sleep(event_exec *x, double timeout_s) {
  struct timespec until;
  clock_gettime(CLOCK_MONOTONIC, &until);
  long long ns = until.tv_nsec + (long long)(timeout_s * 1e9);
  until.tv_sec += (time_t)(ns / 1000000000LL);
  until.tv_nsec = (long)(ns % 1000000000LL);
  pthread_mutex_lock(&x->wake_mu);
  while (!x->woken)
    if (pthread_cond_timedwait(&x->wake_cv, &x->wake_mu, &until) != 0) break;
  x->woken = 0;
  pthread_mutex_unlock(&x->wake_mu);
}

static void set_failed(event_exec *x) {
  atomic_store(&x->state, -1);
}

/* Steps while possible. may_block: the stepping thread (may wait for acknowledgements). */
static void advance(event_exec *x, int may_block) {
  cfs_node *node = x->node;
  cfs_core *core = x->core;
  x->drv.may_block = may_block;
  if (core->publishing >= 0) { /* a step whose outputs are not all out yet */
    if (!may_block) {
      wake_stepper(x);
      return;
    }
    if (cfs_core_finish_publish(core, &dds_io, &x->drv, x->err, sizeof x->err) != 0) {
      set_failed(x);
      return;
    }
    atomic_store(&x->steps, core->steps);
  }
  cfs_node_drain_control(node);
  if (cfs_node_aborted(node, x->err, sizeof x->err)) {
    set_failed(x);
    return;
  }
  for (;;) {
    int64_t tick = cfs_core_next_tick(core);
    const cfs_episode *reset = cfs_node_reset_pending(node);
    if (reset && tick > reset->end_tick) { /* the reset blocks: the main thread runs it */
      atomic_store(&x->state, 2);
      wake_stepper(x);
      return;
    }
    if (tick > x->start->end_tick) {
      if (cfs_node_report_blocked(node, x->start->end_tick, x->err, sizeof x->err) != 0)
        set_failed(x);
      else
        atomic_store(&x->state, 1);
      return;
    }
    if (tick > cfs_node_horizon(node)) {
      if (cfs_node_report_blocked(node, tick - 1, x->err, sizeof x->err) != 0) set_failed(x);
      return;
    }
    int rc = cfs_core_step(core, tick, -1, &dds_io, &x->drv, x->err, sizeof x->err);
    atomic_store(&x->steps, core->steps);
    if (rc == CFS_CORE_LATER) return; /* not there yet: the next arrival calls us again */
    if (rc == CFS_NODE_WOULD_BLOCK) { /* a full history: the stepping thread goes on */
      wake_stepper(x);
      return;
    }
    if (rc != 0 || cfs_node_progress(node, tick, x->err, sizeof x->err) != 0) {
      set_failed(x);
      return;
    }
  }
}

/* Step from whichever thread calls: DDS's listener (may_block 0) or the stepping thread. */
static void kick_from(event_exec *x, int may_block) {
  atomic_store(&x->pending, 1);
  while (atomic_load(&x->pending)) {
    if (pthread_mutex_trylock(&x->mu) != 0) return; /* the holder sees pending and goes on */
    atomic_store(&x->pending, 0);
    if (atomic_load(&x->state) == 0) advance(x, may_block);
    pthread_mutex_unlock(&x->mu);
  }
}

static void kick(void *arg) {
  kick_from(arg, 0);
}

static int init_wake(event_exec *x) {
  pthread_condattr_t ca;
  if (pthread_condattr_init(&ca) != 0) return -1;
  int rc = pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
  if (rc == 0) rc = pthread_cond_init(&x->wake_cv, &ca);
  pthread_condattr_destroy(&ca);
  if (rc != 0) return -1;
  if (pthread_mutex_init(&x->wake_mu, NULL) != 0) {
    pthread_cond_destroy(&x->wake_cv);
    return -1;
  }
  if (pthread_mutex_init(&x->mu, NULL) != 0) {
    pthread_mutex_destroy(&x->wake_mu);
    pthread_cond_destroy(&x->wake_cv);
    return -1;
  }
  return 0;
}

static int run_tasks_event(cfs_node *node, cfs_participant *p, cfs_core *core, int n_vehicles,
                           const cfs_start_info *start, const cfs_rebuild *rb,
                           double wait_timeout_s, char *err, size_t errlen) {
  event_exec *x = calloc(1, sizeof *x);
  if (!x) {
    snprintf(err, errlen, "out of memory");
    return -1;
  }
  *x = (event_exec){.node = node,
                    .p = p,
                    .core = core,
                    .drv = {.node = node, .n_vehicles = n_vehicles, .poll = 1},
                    .start = start};
  if (init_wake(x) != 0) {
    free(x);
    snprintf(err, errlen, "cannot create the stepping thread's locks");
    return -1;
  }
  int rc = -1;
  if (cfs_node_set_data_listener(node, kick, x, x->err, sizeof x->err) != 0) goto out;
  long long seen = -1;
  double last_change = cfs_now_s();
  for (;;) {
    /* safety net, the first steps, and whatever a full history left to this thread */
    kick_from(x, 1);
    int st = atomic_load(&x->state);
    if (st == 1) { /* every tick done: the Stop follows, or a reset after the last tick */
      pthread_mutex_lock(&x->mu);
      cfs_node_drain_control(node);
      int stopped = cfs_node_stopped(node), aborted = cfs_node_aborted(node, x->err, sizeof x->err);
      if (cfs_node_reset_pending(node)) atomic_store(&x->state, st = 2);
      pthread_mutex_unlock(&x->mu);
      if (aborted) break;
      if (stopped && st == 1) {
        rc = 0;
        break;
      }
      if (st == 1 && cfs_now_s() - last_change > wait_timeout_s) {
        snprintf(x->err, sizeof x->err, "no Stop from the time-master within %.1f s",
                 wait_timeout_s);
        break;
      }
    }
    if (st == 2) {
      pthread_mutex_lock(&x->mu); /* no callback steps while the episode changes */
      int r = exec_reset(node, p, core, &x->drv, start, rb, x->err, sizeof x->err);
      atomic_store(&x->state, r == 0 ? 0 : r == 1 ? 1 : -1);
      pthread_mutex_unlock(&x->mu);
      if (r != 0) {
        if (r == 1) rc = 0;
        break;
      }
      seen = -1;
      continue;
    }
    if (st < 0) break;
    long long steps = atomic_load(&x->steps);
    if (steps != seen) {
      seen = steps;
      last_change = cfs_now_s();
    } else if (st == 0 && cfs_now_s() - last_change > CFS_BLOCKED_REPORT_S &&
               pthread_mutex_trylock(&x->mu) == 0) {
      /* waiting long: report exactly how far we are (see cfs_node_report_blocked) */
      int64_t next = cfs_core_next_tick(core);
      if (core->publishing < 0 && next <= start->end_tick && next <= cfs_node_horizon(node))
        cfs_node_report_blocked(node, next - 1, err, errlen);
      pthread_mutex_unlock(&x->mu);
    }
    if (st == 0 && cfs_now_s() - last_change > wait_timeout_s) {
      pthread_mutex_lock(&x->mu);
      snprintf(x->err, sizeof x->err, "no step possible for %.1f s (inputs or grant missing)",
               wait_timeout_s);
      atomic_store(&x->state, -1);
      pthread_mutex_unlock(&x->mu);
      break;
    }
    stepper_sleep(x, 0.05); /* woken at once when a full history left work here */
  }
  if (rc != 0) {
    pthread_mutex_lock(&x->mu);
    snprintf(err, errlen, "%s", x->err[0] ? x->err : "stepping failed");
    pthread_mutex_unlock(&x->mu);
  }
out:
  /* the node (and its listener) is destroyed by the caller; keep x alive until then */
  pthread_mutex_lock(&x->mu);
  atomic_store(&x->state, -1);
  pthread_mutex_unlock(&x->mu);
  cfs_node_detach_listener(node);
  pthread_mutex_destroy(&x->mu);
  pthread_mutex_destroy(&x->wake_mu);
  pthread_cond_destroy(&x->wake_cv);
  free(x);
  return rc;
}

int cfs_exec_dds(cfs_participant *p, const cfs_run_params *run, uint64_t config_digest,
                 uint64_t type_hash, const cfs_rebuild *rebuild) {
  char err[1024] = "";
  int rc = CFS_EXIT_ERROR;
  cfs_node_config cfg = {p->name, p->role, run, config_digest, type_hash};
  int n_vehicles = (int)run->vehicles;
  cfs_core core;
  memset(&core, 0, sizeof core);
  cfs_node *node = cfs_node_create(&cfg, err, sizeof err);
  if (!node || cfs_core_init(&core, p, 1, n_vehicles, err, sizeof err) != 0) goto done;
  dds_drv d = {.node = node, .n_vehicles = n_vehicles, .may_block = 1};
  const char *topics[CFS_MAX_TASKS * CFS_MAX_TASK_PORTS];
  int indices[CFS_MAX_TASKS * CFS_MAX_TASK_PORTS], n_topics = 0;
  for (int k = 0; k < core.n_tasks; k++) { /* the core's tasks: p's, in declared order */
    cfs_core_task *ct = &core.tasks[k];
    const cfs_task *t = ct->t;
    cfs_node_add_rate(node, t->rate_hz);
    for (int i = 0; i < t->n_in; i++) {
      if ((ct->in_port[i] =
               find_reader(node, topics, &n_topics, indices, &t->in[i], err, sizeof err)) < 0)
        goto done;
      cfs_node_set_read_rate(node, ct->in_port[i], t->rate_hz);
    }
    for (int o = 0; o < t->n_out; o++)
      if ((ct->out_port[o] = cfs_node_add_writer(node, t->out[o].topic, t->out[o].type, t->rate_hz,
                                                 t->out[o].offset_periods, err, sizeof err)) < 0)
        goto done;
  }
  cfs_start_info start;
  if (cfs_node_join(node, &start, err, sizeof err) != 0) goto done;
  cfs_core_start(&core, start.base_rate_hz);
  if (cfs_node_ready(node, err, sizeof err) != 0 ||
      cfs_core_initial(&core, &dds_io, &d, err, sizeof err) != 0)
    goto done;
  int ran = run->exec == CFS_EXEC_LISTENER
                ? run_tasks_event(node, p, &core, n_vehicles, &start, rebuild,
                                  run->stall_timeout_s + 5.0, err, sizeof err)
                : run_tasks(node, p, &core, &d, &start, rebuild, err, sizeof err);
  if (ran == 0) rc = CFS_EXIT_OK;
done:
  if (rc != CFS_EXIT_OK) {
    if (node && cfs_node_aborted(node, NULL, 0)) rc = CFS_EXIT_ABORTED;
    fprintf(stderr, "cfsim-%s (%s): %s\n", p->role, p->name, err);
  }
  cfs_core_free(&core);
  cfs_node_destroy(node);
  return rc;
}

int cfs_service_main(int argc, char **argv, const cfs_service *svc) {
  const char *name = NULL, *type_hash_hex = NULL;
  /* --type-hash exists to test the time-master's refusal of a participant built from another IDL */
  const cfs_cli_option own[] = {{"name", 1, &name}, {"type-hash", 1, &type_hash_hex}};
  char program[64], usage[256];
  const char *base = strrchr(argv[0], '/');
  if (svc->role)
    snprintf(program, sizeof program, "cfsim-%s", svc->role);
  else /* a test or SDK participant: its own executable's name */
    snprintf(program, sizeof program, "%s", base ? base + 1 : argv[0]);
  snprintf(usage, sizeof usage,
           "--scenario NAME|FILE [--set key=value]... %s\n"
           "  Runs the %s participant of a cfsim run; DDS settings come from CYCLONEDDS_URI.\n",
           svc->role ? "[--name NAME]" : "--name NAME", svc->role ? svc->role : "named");
  const cfs_cli cli = {program, usage, own, 2, 0};
  cfs_scenario sc;
  int rc = cfs_cli_parse(&cli, argc, argv, &sc, NULL);
  if (rc >= 0) return rc;
  if (!svc->role && !name) {
    cfs_cli_usage(&cli);
    cfs_scenario_free(&sc);
    return CFS_EXIT_USAGE;
  }
  uint64_t type_hash = type_hash_hex ? strtoull(type_hash_hex, NULL, 16) : CFS_TYPE_HASH;
  const char *role = svc->role ? svc->role : name; /* no fixed role: the name is the role */
  char err[1024];
  cfs_run_params run;
  cfs_participant p;
  memset(&p, 0, sizeof p);
  snprintf(p.name, sizeof p.name, "%s", name ? name : role);
  snprintf(p.role, sizeof p.role, "%s", role);
  /* the whole scenario, not only this service's sections: started by hand, a participant
   * refuses a bad value at once, as the launcher would, instead of waiting for the time-master */
  if (cfs_registry_check(&sc, err, sizeof err) != 0 ||
      cfs_run_params_load(&sc, &run, err, sizeof err) != 0 ||
      svc->create(&p, &sc, &run, err, sizeof err) != 0) {
    fprintf(stderr, "cfsim-%s: %s\n", role, err);
    cfs_scenario_free(&sc);
    return CFS_EXIT_USAGE;
  }
  uint64_t digest = cfs_scenario_digest(&sc);
  const cfs_rebuild rebuild = {svc, &sc};
  rc = cfs_exec_dds(&p, &run, digest, type_hash, &rebuild);
  cfs_participant_destroy(&p);
  cfs_scenario_free(&sc);
  return rc;
}
