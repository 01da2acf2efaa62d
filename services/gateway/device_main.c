/* cfsim-device: a stand-in for a board behind cfsim-gateway. No DDS: it listens on UDP, speaks
 * the wire format (WIRE.md) and runs the service's own model code, the same participant the
 * service executable would run.
 *
 *   lockstep: every step request is executed once, in sequence order, and answered; a request
 *     seen again is answered again from the cache of the last answer of its task.
 *   real time: the tasks run free at their rates (x the run's real-time factor) on the latest
 *     inputs received, and every step's outputs are sent as they are made.
 *
 * A hello opens a session; its parameters are adopted, or, when the device was given its own
 * --scenario, checked against the device's (a board has its own firmware settings). */
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cfs_cli.h"
#include "cfs_services.h"
#include "cfs_time.h"
#include "gw_task.h"
#include "gw_udp.h"
#include "gw_wire.h"

#define ME "cfsim-device"
#define IDLE_S 1.0 /* real time: no inputs for this long pauses the free-running tasks */
/* real time: an answer made after the device waited this long for a CPU (runnable, not
 * running: the kernel's schedstat) is counted as kept waiting by the machine. A fifth of the
 * 0.83 ms the gateway gives an answer at 1200 Hz: a wait this long can make it miss its tick. */
#define CPU_WAITED_NS 200000
/* real time: an answer that took the device longer than this to make and send, waits for a CPU
 * not counted, is counted as slow: a step costs microseconds, and the gateway gives an answer
 * 0.83 ms at 1200 Hz. This tells a slow device from a loaded machine (or a late network),
 * which makes answers late without making them slow to make. */
#define SLOW_ANSWER_NS 500000

/* Faults injected into the answers for tests: every n-th answer (0 = never) is dropped, sent
 * twice, cut short (garbled), held back, or preceded by the task's previous answer. */
typedef struct {
  unsigned drop, dup, corrupt, delay, stale;
  unsigned delay_ms;
  uint64_t answers, injected;
} fault_plan;

typedef struct {
  uint64_t seq; /* 0: none */
  size_t len;
  uint8_t *bytes;
} cached_answer;

typedef struct {
  uint64_t requests, steps, inputs, answers, duplicates, out_of_order, lost, malformed, version,
      foreign, naks, errors, overruns;
} device_counts;

typedef struct {
  /* configuration */
  char role[32];
  const cfs_service *svc;
  gw_udp_addr listen;
  int fd;
  int check_params; /* 1: --scenario given, hellos are checked against own_params */
  gw_wire_msg *own; /* the device's own parameters (check mode) */
  fault_plan faults;
  long sessions_max; /* exit after this many sessions ended by bye (0: never) */
  double phase_s;    /* real time: tasks step this long after the inputs' earliest arrival */
  long sessions_done;
  /* the session */
  int active;
  uint64_t session;
  struct sockaddr_in peer;
  double realtime;
  int n_vehicles;
  cfs_participant p;
  gw_task_shape shape[CFS_MAX_TASKS];
  void *in_buf[CFS_MAX_TASKS][CFS_MAX_TASK_PORTS], *out_buf[CFS_MAX_TASKS][CFS_MAX_TASK_PORTS];
  gw_wire_seq requests;
  cached_answer cache[CFS_MAX_TASKS], previous[CFS_MAX_TASKS];
  uint8_t *welcome;
  size_t welcome_len;
  /* real time */
  double t0, last_input;
  int have_input[CFS_MAX_TASKS];
  int64_t input_tick[CFS_MAX_TASKS], input_index[CFS_MAX_TASKS];
  int64_t used_index[CFS_MAX_TASKS];    /* index of the inputs of the last step */
  int64_t used_tick[CFS_MAX_TASKS];     /* and their tick */
  uint64_t age_steps[CFS_MAX_TASKS][2]; /* steps on new inputs, steps on those of the last */
  double next_due[CFS_MAX_TASKS];
  uint64_t rt_steps[CFS_MAX_TASKS], answer_seq;
  /* the kernel's run-queue wait of this thread (-1: not known), at the session's start and
   * when the device last went to wait for a datagram; answers made after a longer wait */
  int schedstat_fd;
  int64_t cpu_wait_ns0, cpu_wait_mark_ns;
  uint64_t answers_kept_waiting;
  uint64_t answers_slow; /* real time: answers slow to make and send (SLOW_ANSWER_NS) */
  device_counts n, total;
  /* buffers */
  double *store, *values;
  size_t store_cap;
  size_t tx_len;
  uint8_t rx[GW_WIRE_MAX_DATAGRAM], tx[GW_WIRE_MAX_DATAGRAM];
  gw_wire_msg msg, out;
} device;

static volatile sig_atomic_t stop_requested;
static void on_signal(int sig) {
  (void)sig;
  stop_requested = 1;
}

/* ---- sending ---------------------------------------------------------------------------- */

static void send_to(device *d, const uint8_t *data, size_t len, const struct sockaddr_in *to) {
  if (gw_udp_send(d->fd, data, len, to) != 0 && errno != ECONNREFUSED)
    fprintf(stderr, ME ": send: %s\n", strerror(errno));
}

static int encode_out(device *d) {
  char why[GW_WIRE_TEXT_LEN];
  if (gw_wire_encode(&d->out, d->tx, sizeof d->tx, &d->tx_len, why, sizeof why) == GW_WIRE_OK)
    return 0;
  fprintf(stderr, ME ": cannot encode a %s: %s\n", gw_wire_type_name(d->out.type), why);
  return -1;
}

static void reset_out(device *d, gw_msg_type type, uint64_t session) {
  gw_wire_msg *m = &d->out;
  m->type = type;
  m->session = session;
  m->seq = 0;
  m->time_us = 0;
  m->n_tasks = 0;
  m->n_params = 0;
  m->text[0] = '\0';
  memset(&m->ports, 0, sizeof m->ports);
}

/* An error or NAK with a reason, to `to`. */
static void complain(device *d, gw_msg_type type, uint64_t session, uint64_t seq,
                     const struct sockaddr_in *to, const char *fmt, const char *reason) {
  reset_out(d, type, session);
  d->out.seq = seq;
  snprintf(d->out.text, sizeof d->out.text, fmt, reason);
  if (type == GW_MSG_NAK)
    d->n.naks++;
  else
    d->n.errors++;
  if (encode_out(d) == 0) send_to(d, d->tx, d->tx_len, to);
}

static int every(unsigned n, uint64_t count) {
  return n > 0 && count % n == 0;
}

/* Sends an answer to the peer, with the faults of the plan. */
static void send_answer(device *d, const uint8_t *data, size_t len, int task) {
  fault_plan *f = &d->faults;
  uint64_t k = ++f->answers;
  d->n.answers++;
  if (every(f->drop, k)) {
    f->injected++;
    return;
  }
  if (every(f->corrupt, k)) {
    f->injected++;
    send_to(d, data, len / 2, &d->peer); /* cut short: the gateway sees a truncated message */
    return;
  }
  if (every(f->delay, k)) {
    f->injected++;
    /* longer than the gateway's first retransmission */
    struct timespec hold = {(time_t)(f->delay_ms / 1000u), (long)(f->delay_ms % 1000u) * 1000000L};
    nanosleep(&hold, NULL);
  }
  if (every(f->stale, k) && d->previous[task].seq) {
    f->injected++;
    send_to(d, d->previous[task].bytes, d->previous[task].len, &d->peer);
  }
  send_to(d, data, len, &d->peer);
  if (every(f->dup, k)) {
    f->injected++;
    send_to(d, data, len, &d->peer);
  }
}

static int cache_put(cached_answer *c, uint64_t seq, const uint8_t *data, size_t len) {
  if (!c->bytes && !(c->bytes = malloc(GW_WIRE_MAX_DATAGRAM))) return -1;
  memcpy(c->bytes, data, len);
  c->len = len;
  c->seq = seq;
  return 0;
}

/* ---- sessions --------------------------------------------------------------------------- */

static void print_counts(const device *d, const device_counts *n, const char *what) {
  fprintf(stderr,
          ME " (%s, %s) %s: %" PRIu64 " requests, %" PRIu64 " steps, %" PRIu64 " inputs, %" PRIu64
             " answers; duplicate %" PRIu64
             " (requests answered from the cache, inputs dropped), out-of-order %" PRIu64
             ", lost %" PRIu64 ", malformed %" PRIu64 ", version %" PRIu64 ", foreign %" PRIu64
             ", naks %" PRIu64 ", errors %" PRIu64 ", overruns %" PRIu64
             ", faults injected %" PRIu64 "\n",
          d->role, d->listen.text, what, n->requests, n->steps, n->inputs, n->answers,
          n->duplicates, n->out_of_order, n->lost, n->malformed, n->version, n->foreign, n->naks,
          n->errors, n->overruns, d->faults.injected);
}

/* device_counts holds only uint64_t counters */
static void add_counts(device_counts *to, const device_counts *from) {
  const uint64_t *f = (const uint64_t *)from;
  uint64_t *t = (uint64_t *)to;
  for (size_t i = 0; i < sizeof *from / sizeof(uint64_t); i++)
    t[i] += f[i];
}

static void close_model(device *d) {
  cfs_participant_destroy(&d->p);
  for (int k = 0; k < CFS_MAX_TASKS; k++) {
    for (int i = 0; i < CFS_MAX_TASK_PORTS; i++) {
      free(d->in_buf[k][i]);
      free(d->out_buf[k][i]);
      d->in_buf[k][i] = d->out_buf[k][i] = NULL;
    }
    d->cache[k].seq = d->previous[k].seq = 0;
  }
}

/* How long this thread has waited, runnable, for a CPU in all (ns), from the kernel's
 * schedstat (Linux); -1 where the kernel does not say. Real time: an answer comes late either
 * because the device is slow or because the machine kept it waiting for a CPU, and only this
 * tells the two apart (tests/integration/test_gateway_realtime.sh). */
static int64_t cpu_wait_ns(const device *d) {
  char text[96];
  long long on_cpu_ns, waited_ns;
  if (d->schedstat_fd < 0) return -1;
  ssize_t n = pread(d->schedstat_fd, text, sizeof text - 1, 0);
  if (n <= 0) return -1;
  text[n] = '\0';
  return sscanf(text, "%lld %lld", &on_cpu_ns, &waited_ns) == 2 ? waited_ns : -1;
}

/* Ends the session (if any): its counts are printed and added to the totals. */
static void end_session(device *d, const char *why) {
  if (d->active) {
    char what[96];
    snprintf(what, sizeof what, "session %016" PRIx64 " %s", d->session, why);
    print_counts(d, &d->n, what);
    for (int k = 0; d->realtime > 0 && k < d->p.n_tasks; k++)
      fprintf(stderr,
              ME " (%s) task '%s': %" PRIu64 " steps on new inputs, %" PRIu64
                 " on those of the step before (late inputs)\n",
              d->role, d->p.tasks[k].name, d->age_steps[k][0], d->age_steps[k][1]);
    int64_t wait_ns = cpu_wait_ns(d);
    if (d->realtime > 0)
      fprintf(stderr,
              ME " (%s): %" PRIu64 " of %" PRIu64 " answers took over %.1f ms to make and send, "
                 "waits for a CPU not counted (a slow device)\n",
              d->role, d->answers_slow, d->n.answers, 1e-6 * SLOW_ANSWER_NS);
    if (d->realtime > 0 && wait_ns >= 0 && d->cpu_wait_ns0 >= 0)
      fprintf(stderr,
              ME " (%s): waited for a CPU %.1f ms in the session; %" PRIu64 " of %" PRIu64
                 " answers made after a wait of more than %.1f ms (the kernel's schedstat)\n",
              d->role, 1e-6 * (double)(wait_ns - d->cpu_wait_ns0), d->answers_kept_waiting,
              d->n.answers, 1e-6 * CPU_WAITED_NS);
    close_model(d);
    d->active = 0;
  }
  add_counts(&d->total, &d->n);
  memset(&d->n, 0, sizeof d->n);
}

/* The participant for a hello, or -1 with why. */
static int open_model(device *d, const gw_wire_msg *hello, char *why, size_t whylen) {
  if (strcmp(hello->role, d->role) != 0) {
    snprintf(why, whylen, "this device runs the %s, not the %s", d->role, hello->role);
    return -1;
  }
  if (d->check_params && gw_params_compare(d->own, hello, why, whylen) != 0) return -1;
  cfs_scenario sc;
  if (gw_params_scenario(hello, &sc, why, whylen) != 0) return -1;
  cfs_run_params run;
  memset(&d->p, 0, sizeof d->p);
  snprintf(d->p.name, sizeof d->p.name, "%s", d->role);
  snprintf(d->p.role, sizeof d->p.role, "%s", d->role);
  int rc = cfs_run_params_load(&sc, &run, why, whylen);
  if (rc == 0 && run.vehicles != (long)hello->vehicles) {
    snprintf(why, whylen, "the hello says %u vehicles, its run.vehicles %ld", hello->vehicles,
             run.vehicles);
    rc = -1;
  }
  if (rc == 0) rc = d->svc->create(&d->p, &sc, &run, why, whylen);
  cfs_scenario_free(&sc);
  if (rc == 0) rc = gw_task_compare(&d->p, hello, why, whylen);
  if (rc == 0) rc = gw_task_shapes(&d->p, d->shape, why, whylen);
  if (rc != 0) {
    close_model(d);
    return -1;
  }
  d->n_vehicles = (int)hello->vehicles;
  for (int k = 0; k < d->p.n_tasks; k++) {
    const gw_task_shape *s = &d->shape[k];
    for (int i = 0; i < s->n_in; i++)
      if (!(d->in_buf[k][i] = calloc((size_t)d->n_vehicles, s->in_type[i]->size))) rc = -1;
    for (int o = 0; o < s->n_out; o++)
      if (!(d->out_buf[k][o] = calloc((size_t)d->n_vehicles, s->out_type[o]->size))) rc = -1;
  }
  if (rc != 0) {
    snprintf(why, whylen, "out of memory");
    close_model(d);
  }
  return rc;
}

static void on_hello(device *d, const gw_wire_msg *m, const struct sockaddr_in *from) {
  if (d->active && m->session == d->session) { /* the welcome was lost: say it again */
    d->n.duplicates++;
    send_to(d, d->welcome, d->welcome_len, from);
    return;
  }
  end_session(d, "replaced by a new session");
  char why[GW_WIRE_TEXT_LEN];
  if (open_model(d, m, why, sizeof why) != 0) {
    complain(d, GW_MSG_ERROR, m->session, 0, from, "%s", why);
    fprintf(stderr, ME " (%s): refused session %016" PRIx64 ": %s\n", d->role, m->session, why);
    return;
  }
  d->active = 1;
  d->session = m->session;
  d->peer = *from;
  d->realtime = m->realtime;
  d->requests.last = 0;
  d->answer_seq = 0;
  d->t0 = 0;
  d->cpu_wait_ns0 = d->cpu_wait_mark_ns = cpu_wait_ns(d);
  d->answers_kept_waiting = 0;
  d->answers_slow = 0;
  for (int k = 0; k < CFS_MAX_TASKS; k++) {
    d->have_input[k] = 0;
    d->rt_steps[k] = 0;
    memset(d->age_steps[k], 0, sizeof d->age_steps[k]);
    d->used_index[k] = d->used_tick[k] = -1;
  }
  reset_out(d, GW_MSG_WELCOME, d->session);
  snprintf(d->out.text, sizeof d->out.text, ME " %s, pid %d, %s parameters, %s", d->role,
           (int)getpid(), d->check_params ? "checked" : "adopted",
           d->realtime > 0 ? "real time" : "lockstep");
  if (encode_out(d) != 0) return;
  if (!d->welcome && !(d->welcome = malloc(GW_WIRE_MAX_DATAGRAM))) return;
  memcpy(d->welcome, d->tx, d->tx_len);
  d->welcome_len = d->tx_len;
  send_to(d, d->welcome, d->welcome_len, from);
}

/* Real time: the first time task k is due at or after (strictly after, if `strictly`) wall
 * time t, on its grid: phase_s after t0, then every period. */
static double due_after(const device *d, int k, double t, int strictly) {
  double period = 1.0 / (d->p.tasks[k].rate_hz * d->realtime), first = d->t0 + d->phase_s;
  if (t < first) return first;
  double n = ceil((t - first) / period);
  if (strictly && first + n * period <= t) n += 1;
  return first + n * period;
}

/* The message's samples into the task's input buffers, or -1 with why. */
static int take_inputs(device *d, const gw_wire_msg *m, char *why, size_t whylen) {
  const gw_task_shape *s = &d->shape[m->task];
  if (gw_wire_ports_check(&m->ports, s->n_in, d->n_vehicles, s->in_values, NULL, why, whylen) != 0)
    return -1;
  for (int i = 0; i < s->n_in; i++)
    gw_samples_unpack(s->in_type[i], m->ports.values[i], d->n_vehicles, d->in_buf[m->task][i]);
  return 0;
}

/* Runs one step (or initial) of task k and encodes its answer into d->tx. */
static int run_step(device *d, int k, const cfs_step_ctx *ctx, int initial, uint64_t seq, char *why,
                    size_t whylen) {
  const cfs_task *t = &d->p.tasks[k];
  const gw_task_shape *s = &d->shape[k];
  void *outs[CFS_MAX_TASK_PORTS] = {0};
  for (int o = 0; o < s->n_out; o++)
    if (!initial || s->out_initial[o]) outs[o] = d->out_buf[k][o];
  if (d->realtime > 0 && !initial && d->cpu_wait_mark_ns >= 0 &&
      cpu_wait_ns(d) - d->cpu_wait_mark_ns > CPU_WAITED_NS)
    d->answers_kept_waiting++; /* since it went to wait for the datagram that made this due */
  int rc = initial ? t->initial(d->p.self, ctx, NULL, outs, why, whylen)
                   : t->step(d->p.self, ctx, (const void *const *)d->in_buf[k], outs, why, whylen);
  if (rc != 0) return -1;
  d->n.steps++;
  reset_out(d, GW_MSG_ANSWER, d->session);
  d->out.seq = seq;
  d->out.task = (uint32_t)k;
  d->out.tick = ctx->tick;
  gw_wire_ports *p = &d->out.ports;
  p->n = s->n_out;
  p->n_vehicles = d->n_vehicles;
  double *v = d->values;
  for (int o = 0; o < s->n_out; o++) {
    if (!outs[o]) continue;
    p->present[o] = 1;
    p->n_values[o] = s->out_values[o];
    p->values[o] = v;
    gw_samples_pack(s->out_type[o], outs[o], d->n_vehicles, v);
    v += (size_t)s->out_values[o] * (size_t)d->n_vehicles;
  }
  /* + 1: time_us 0 means "absent" on the wire, and the first answer may go out at t0 itself */
  if (d->realtime > 0 && !initial) d->out.time_us = (uint64_t)((cfs_now_s() - d->t0) * 1e6) + 1;
  if (gw_wire_encode(&d->out, d->tx, sizeof d->tx, &d->tx_len, why, whylen) != GW_WIRE_OK)
    return -1;
  return 0;
}

static void on_step(device *d, const gw_wire_msg *m, const struct sockaddr_in *from) {
  d->n.requests++;
  cached_answer *c = m->task < (uint32_t)d->p.n_tasks ? &d->cache[m->task] : NULL;
  if (c && c->seq == m->seq) { /* asked again: the answer was lost or late; never step twice */
    d->n.duplicates++;
    send_to(d, c->bytes, c->len, from);
    return;
  }
  gw_seq_class cls = gw_wire_seq_classify(&d->requests, m->seq);
  if (cls == GW_SEQ_DUPLICATE || cls == GW_SEQ_OLD) { /* answered long ago */
    d->n.out_of_order++;
    return;
  }
  char why[GW_WIRE_TEXT_LEN] = "";
  if (cls == GW_SEQ_GAP && d->realtime <= 0)
    snprintf(why, sizeof why,
             "request %" PRIu64 " but %" PRIu64 " never came (lockstep sends one at a time)",
             m->seq, d->requests.last + 1);
  else if (!c)
    snprintf(why, sizeof why, "task %u: this %s has %d tasks", m->task, d->role, d->p.n_tasks);
  else if (m->initial && !d->p.tasks[m->task].initial)
    snprintf(why, sizeof why, "task '%s' has no initial outputs", d->p.tasks[m->task].name);
  if (!why[0] && (m->initial || take_inputs(d, m, why, sizeof why) == 0)) {
    const cfs_task *t = &d->p.tasks[m->task];
    cfs_step_ctx ctx = {m->tick, m->index, 1.0 / t->rate_hz, d->n_vehicles, t->task_ctx};
    if (run_step(d, (int)m->task, &ctx, m->initial, m->seq, why, sizeof why) == 0) {
      gw_wire_seq_accept(&d->requests, m->seq);
      /* the previous answer is kept only to inject a stale one (--faults stale) */
      if (c->seq && d->faults.stale) cache_put(&d->previous[m->task], c->seq, c->bytes, c->len);
      if (cache_put(c, m->seq, d->tx, d->tx_len) == 0) {
        send_answer(d, c->bytes, c->len, (int)m->task);
        return;
      }
      snprintf(why, sizeof why, "out of memory");
    }
  }
  complain(d, GW_MSG_ERROR, d->session, m->seq, from, "%s", why);
}

static void on_input(device *d, const gw_wire_msg *m, const struct sockaddr_in *from) {
  switch (gw_wire_seq_classify(&d->requests, m->seq)) {
  case GW_SEQ_DUPLICATE:
    d->n.duplicates++;
    return;
  case GW_SEQ_OLD:
    d->n.out_of_order++;
    return; /* newer inputs are there already */
  default:
    break;
  }
  char why[GW_WIRE_TEXT_LEN] = "";
  if (d->realtime <= 0)
    snprintf(why, sizeof why, "input message in a lockstep session");
  else if (m->task >= (uint32_t)d->p.n_tasks)
    snprintf(why, sizeof why, "task %u: this %s has %d tasks", m->task, d->role, d->p.n_tasks);
  if (why[0] || take_inputs(d, m, why, sizeof why) != 0) {
    complain(d, GW_MSG_ERROR, d->session, m->seq, from, "%s", why);
    return;
  }
  d->n.lost += gw_wire_seq_accept(&d->requests, m->seq);
  d->n.inputs++;
  double now = cfs_now_s();
  d->last_input = now;
  d->have_input[m->task] = 1;
  d->input_tick[m->task] = m->tick;
  d->input_index[m->task] = m->index;
  /* The device's clock: its tasks are due phase_s after the wall times the inputs are sent
   * for (a step's index over its rate), on the grid of the earliest arrival seen. Started at
   * the first inputs alone, a first datagram the machine delayed would set every step after
   * it that much later than its inputs come, and the answers miss their ticks for the whole
   * run; the earliest arrival is the grid the inputs keep when nothing delays them. */
  double grid = now - (double)m->index / (d->p.tasks[m->task].rate_hz * d->realtime);
  if (d->t0 == 0) {
    d->t0 = grid;
    for (int k = 0; k < d->p.n_tasks; k++)
      d->next_due[k] = due_after(d, k, now, 0);
  } else if (grid < d->t0) {
    for (int k = 0; k < d->p.n_tasks; k++)
      d->next_due[k] -= d->t0 - grid;
    d->t0 = grid;
  }
}

/* The model's order, kept in real time: tasks due at the same tick step in declared order,
 * so task k does not step on inputs of tick T before every earlier task has stepped on its
 * inputs of the last tick <= T it is due at (known once its period in ticks is). */
static int earlier_tasks_done(const device *d, int k) {
  for (int j = 0; j < k; j++) {
    if (d->input_index[j] <= 0) continue; /* its period is not known yet */
    int64_t period = d->input_tick[j] / d->input_index[j];
    int64_t due = d->input_tick[k] / period * period;
    if (d->used_tick[j] < due) return 0;
  }
  return 1;
}

/* Real time: every task whose time has come steps. Like a flight controller's loop waiting on
 * its sensor queue, a task waits up to half a period for inputs newer than those of its last
 * step, then steps on what it has (counted as late). Returns the wall time at which to look
 * again (0: nothing scheduled). */
static double run_due(device *d) {
  if (!d->active || d->realtime <= 0 || d->t0 == 0) return 0;
  double now = cfs_now_s(), next = 0;
  if (now - d->last_input > IDLE_S) return 0; /* the gateway went quiet: wait for inputs */
  for (int k = 0; k < d->p.n_tasks; k++) {
    double period = 1.0 / (d->p.tasks[k].rate_hz * d->realtime), look = d->next_due[k];
    if (now >= d->next_due[k] && d->have_input[k]) {
      int fresh = d->input_index[k] > d->used_index[k];
      if ((!fresh || !earlier_tasks_done(d, k)) && now < d->next_due[k] + 0.5 * period) {
        look = d->next_due[k] + 0.5 * period; /* an arrival wakes us earlier */
      } else {
        d->age_steps[k][fresh ? 0 : 1]++;
        d->used_index[k] = d->input_index[k];
        d->used_tick[k] = d->input_tick[k];
        cfs_step_ctx ctx = {d->input_tick[k], (int64_t)d->rt_steps[k]++,
                            1.0 / d->p.tasks[k].rate_hz, d->n_vehicles, d->p.tasks[k].task_ctx};
        char why[GW_WIRE_TEXT_LEN];
        const double made_from = cfs_now_s();
        const int64_t waited_from = cpu_wait_ns(d);
        if (run_step(d, k, &ctx, 0, ++d->answer_seq, why, sizeof why) != 0) {
          complain(d, GW_MSG_ERROR, d->session, 0, &d->peer, "%s", why);
          end_session(d, "failed");
          return 0;
        }
        send_answer(d, d->tx, d->tx_len, k);
        const int64_t waited_to = cpu_wait_ns(d);
        const int64_t waited = waited_from >= 0 && waited_to >= 0 ? waited_to - waited_from : 0;
        if (1e9 * (cfs_now_s() - made_from) - (double)waited > SLOW_ANSWER_NS) d->answers_slow++;
        d->next_due[k] += period;
        if (d->next_due[k] < now) { /* more than a period late: skip, do not burst */
          d->n.overruns++;
          d->next_due[k] = due_after(d, k, now, 1); /* on the grid, not a period after now */
        }
        look = d->next_due[k];
      }
    } else if (now >= d->next_due[k]) {
      d->next_due[k] = look = due_after(d, k, now, 1);
    }
    if (next == 0 || look < next) next = look;
  }
  return next;
}

static int same_peer(const device *d, const struct sockaddr_in *from) {
  return d->active && from->sin_addr.s_addr == d->peer.sin_addr.s_addr &&
         from->sin_port == d->peer.sin_port;
}

static void on_datagram(device *d, long n, const struct sockaddr_in *from) {
  char why[GW_WIRE_TEXT_LEN];
  gw_wire_status st =
      n > 0 ? gw_wire_decode(&d->msg, d->rx, (size_t)n, d->store, d->store_cap, why, sizeof why)
            : GW_WIRE_MALFORMED;
  if (n <= 0) snprintf(why, sizeof why, "an empty or oversized datagram");
  if (st != GW_WIRE_OK) {
    if (st == GW_WIRE_VERSION_MISMATCH)
      d->n.version++;
    else
      d->n.malformed++;
    /* from the session's gateway: ask for it again; from anyone else: say what was wrong */
    if (same_peer(d, from))
      complain(d, GW_MSG_NAK, d->session, d->requests.last + 1, from, "unreadable datagram: %s",
               why);
    else
      complain(d, GW_MSG_ERROR, 0, 0, from, "unreadable datagram: %s", why);
    return;
  }
  const gw_wire_msg *m = &d->msg;
  if (m->type == GW_MSG_HELLO) {
    on_hello(d, m, from);
    return;
  }
  if (!d->active || m->session != d->session) {
    d->n.foreign++;
    if (m->type == GW_MSG_STEP || m->type == GW_MSG_INPUT)
      complain(d, GW_MSG_ERROR, m->session, m->seq, from, "%s",
               "no such session here (the device restarted, or another gateway took over)");
    return;
  }
  d->peer = *from; /* the gateway may have moved to another port */
  switch (m->type) {
  case GW_MSG_STEP:
    on_step(d, m, from);
    break;
  case GW_MSG_INPUT:
    on_input(d, m, from);
    break;
  case GW_MSG_BYE:
    end_session(d, "ended by the gateway");
    d->sessions_done++;
    break;
  default:
    d->n.malformed++; /* a device-to-gateway message sent to the device */
  }
}

/* ---- main ------------------------------------------------------------------------------- */

static int parse_faults(const char *spec, fault_plan *f, char *err, size_t errlen) {
  char buf[256];
  snprintf(buf, sizeof buf, "%s", spec);
  f->delay_ms = 60;
  char *save = NULL;
  for (char *item = strtok_r(buf, ",", &save); item; item = strtok_r(NULL, ",", &save)) {
    char *eq = strchr(item, '=');
    char *end = NULL;
    unsigned long v = eq ? strtoul(eq + 1, &end, 10) : 0;
    if (!eq || !eq[1] || *end || v > 1000000) {
      snprintf(err, errlen, "--faults '%s': expected name=N items, N = 0..1000000", spec);
      return -1;
    }
    *eq = '\0';
    unsigned *slot = strcmp(item, "drop") == 0       ? &f->drop
                     : strcmp(item, "dup") == 0      ? &f->dup
                     : strcmp(item, "corrupt") == 0  ? &f->corrupt
                     : strcmp(item, "delay") == 0    ? &f->delay
                     : strcmp(item, "stale") == 0    ? &f->stale
                     : strcmp(item, "delay_ms") == 0 ? &f->delay_ms
                                                     : NULL;
    if (!slot) {
      snprintf(err, errlen,
               "--faults: unknown fault '%s' (drop, dup, corrupt, delay, stale, "
               "delay_ms)",
               item);
      return -1;
    }
    *slot = (unsigned)v;
  }
  return 0;
}

int main(int argc, char **argv) {
  const char *role = NULL, *listen_at = NULL, *faults = NULL, *sessions_arg = NULL,
             *phase_arg = NULL;
  const cfs_cli_option own[] = {{"role", 1, &role},
                                {"listen", 1, &listen_at},
                                {"sessions", 1, &sessions_arg},
                                {"faults", 1, &faults},
                                {"phase-us", 1, &phase_arg}};
  const cfs_cli cli = {
      ME,
      "--role ROLE --listen udp://A.B.C.D:PORT [--scenario NAME|FILE\n"
      "                    [--set key=value]...] [--sessions N] [--phase-us US]\n"
      "                    [--faults SPEC]\n"
      "  Runs the ROLE service's model for a cfsim-gateway, over UDP (no DDS).\n"
      "  --scenario     check every session's parameters against this scenario's\n"
      "                 (default: adopt the parameters the gateway sends)\n"
      "  --sessions N   exit after N sessions have ended (default: run until signalled)\n"
      "  --phase-us US  real time: the tasks step US microseconds into each period, counted\n"
      "                 from the earliest arrival of inputs (default 0)\n"
      "  --faults SPEC  for tests: every N-th answer dropped, sent twice, garbled, held\n"
      "                 back delay_ms (default 60) or preceded by a stale one:\n"
      "                 drop=N,dup=N,corrupt=N,delay=N,stale=N,delay_ms=MS\n",
      own, 5, 1};
  cfs_scenario sc;
  int have_scenario = 0;
  int parsed = cfs_cli_parse(&cli, argc, argv, &sc, &have_scenario);
  if (parsed >= 0) return parsed;
  long sessions = sessions_arg ? strtol(sessions_arg, NULL, 10) : 0;
  double phase_us = phase_arg ? strtod(phase_arg, NULL) : 0;
  if (!role || !listen_at || sessions < 0 || !(phase_us >= 0 && phase_us <= 1e6)) {
    cfs_cli_usage(&cli);
    if (have_scenario) cfs_scenario_free(&sc);
    return CFS_EXIT_USAGE;
  }
  char err[1024];
  device *d = calloc(1, sizeof *d);
  if (!d) {
    fprintf(stderr, ME ": out of memory\n");
    if (have_scenario) cfs_scenario_free(&sc);
    return CFS_EXIT_ERROR;
  }
  int rc = CFS_EXIT_USAGE;
  d->fd = -1;
  d->schedstat_fd = open("/proc/thread-self/schedstat", O_RDONLY | O_CLOEXEC); /* -1: unknown */
  d->sessions_max = sessions;
  d->phase_s = phase_us * 1e-6;
  snprintf(d->role, sizeof d->role, "%s", role);
  if (!(d->svc = cfs_service_find(role))) {
    snprintf(err, sizeof err, "no service has the role '%s'", role);
    goto fail;
  }
  if (faults && parse_faults(faults, &d->faults, err, sizeof err) != 0) goto fail;
  if (gw_udp_parse(listen_at, &d->listen, err, sizeof err) != 0) goto fail;
  if (have_scenario) {
    d->own = calloc(1, sizeof *d->own);
    int ok = d->own != NULL;
    if (!ok) snprintf(err, sizeof err, "out of memory");
    ok = ok && gw_service_params(d->svc, &sc, d->own, err, sizeof err) == 0;
    cfs_scenario_free(&sc);
    have_scenario = 0;
    if (!ok) goto fail;
    d->check_params = 1;
  }
  d->store_cap = (size_t)GW_WIRE_MAX_PORTS * GW_WIRE_MAX_VALUES * GW_WIRE_MAX_VEHICLES;
  d->store = calloc(d->store_cap, sizeof(double));
  d->values = calloc(d->store_cap, sizeof(double));
  if (!d->store || !d->values) {
    snprintf(err, sizeof err, "out of memory");
    goto fail;
  }
  rc = CFS_EXIT_ERROR;
  if ((d->fd = gw_udp_bind(&d->listen, err, sizeof err)) < 0) goto fail;
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  while (!stop_requested && (d->sessions_max == 0 || d->sessions_done < d->sessions_max)) {
    double next = run_due(d), wait = 0.2;
    if (next > 0) {
      wait = next - cfs_now_s();
      if (wait < 0) wait = 0;
    }
    struct sockaddr_in from;
    memset(&from, 0, sizeof from);
    if (d->active && d->realtime > 0) d->cpu_wait_mark_ns = cpu_wait_ns(d);
    long n = gw_udp_recv(d->fd, d->rx, sizeof d->rx, wait, &from);
    if (n == 0) continue;
    if (n < 0 && n != GW_UDP_UNREADABLE) {
      if (errno == ECONNREFUSED) continue; /* an earlier reply found no one */
      snprintf(err, sizeof err, "receive on %s: %s", d->listen.text, strerror(errno));
      goto fail;
    }
    on_datagram(d, n, &from);
  }
  end_session(d, stop_requested ? "cut short by a signal" : "ended");
  print_counts(d, &d->total, "in all");
  rc = CFS_EXIT_OK;
fail:
  if (rc != CFS_EXIT_OK) fprintf(stderr, ME " (%s): %s\n", role, err);
  if (have_scenario) cfs_scenario_free(&sc);
  if (d->active) close_model(d);
  if (d->fd >= 0) close(d->fd);
  if (d->schedstat_fd >= 0) close(d->schedstat_fd);
  for (int k = 0; k < CFS_MAX_TASKS; k++) {
    free(d->cache[k].bytes);
    free(d->previous[k].bytes);
  }
  free(d->welcome);
  free(d->own);
  free(d->store);
  free(d->values);
  free(d);
  return rc;
}
