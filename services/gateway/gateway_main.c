/* cfsim-gateway: stands in for one service (physics, controller, sensors, estimator, odemodel,
 * trajectory) and forwards its steps to an external device over UDP (WIRE.md).
 *
 * It registers with the service's role, topics and rates: it builds the real service's
 * participant only to copy its task table, destroys the model, and gives every task a step that
 * sends the task's inputs to the device and publishes the device's answer as its outputs.
 *   lockstep (run.realtime = 0): one request per step, answered before the step returns; a
 *     lost, late or garbled answer is asked for again, so the run is the all-DDS run, bit for
 *     bit.
 *   real time (run.realtime = F > 0): the time-master paces the run to the wall clock; each
 *     step sends its inputs without waiting, the device runs its tasks free at their rates on
 *     the latest inputs it got, and the step publishes the latest answer that arrived by the
 *     end of its tick. Answers that miss their tick are counted late. */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cfs_build.h"
#include "cfs_cli.h"
#include "cfs_services.h"
#include "cfs_time.h"
#include "gw_task.h"
#include "gw_udp.h"
#include "gw_wire.h"

#define ME "cfsim-gateway"
#define RESEND_FIRST_S 0.02 /* first retransmission of an unanswered request */
#define RESEND_MAX_S 0.25   /* retransmissions back off to this interval */

typedef struct {
  uint64_t requests, answers, retransmits, malformed, version, foreign, duplicates, out_of_order,
      resent_answered, naks;
  /* real time */
  uint64_t inputs, lost, late, stale, age_n, age_max_steps;
  double age_sum_steps, behind_max_s;
} gw_counts;

/* Real time: the latest answer of a task. */
typedef struct {
  int have;
  int64_t input_tick; /* tick of the inputs the device stepped on */
  double arrival_wall;
  double *values[CFS_MAX_TASK_PORTS];
} gw_latest;

typedef struct {
  char role[32];
  gw_udp_addr device;
  int fd;
  uint64_t session, seq;
  gw_wire_seq answered; /* lockstep: requests answered; real time: the device's answers */
  double answer_timeout_s, hello_timeout_s, realtime;
  int n_vehicles, n_tasks;
  gw_task_shape shape[CFS_MAX_TASKS];
  /* the task table's strings, owned here (the model that held them is gone) */
  char task_name[CFS_MAX_TASKS][GW_WIRE_NAME_LEN];
  char in_topic[CFS_MAX_TASKS][CFS_MAX_TASK_PORTS][64];
  char out_topic[CFS_MAX_TASKS][CFS_MAX_TASK_PORTS][64];
  uint32_t tasks_hz[CFS_MAX_TASKS];
  int task_index[CFS_MAX_TASKS];       /* task k's context pointer points at k (forward_step) */
  int64_t period_ticks[CFS_MAX_TASKS]; /* real time: learnt from the first step with index > 0 */
  gw_latest latest[CFS_MAX_TASKS];
  double t0_wall;
  int started;
  double *tx_values, *rx_store;
  size_t store_cap;
  char last_problem[GW_WIRE_TEXT_LEN + 64]; /* the last bad datagram, for a timeout message */
  gw_counts n;
  size_t tx_len;
  uint8_t tx[GW_WIRE_MAX_DATAGRAM], rx[GW_WIRE_MAX_DATAGRAM];
  gw_wire_msg msg, reply;
} gateway;

static uint64_t new_session_id(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  uint64_t x =
      ((uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec) ^ ((uint64_t)getpid() << 40);
  x ^= x >> 33; /* mix, so sessions started close together differ in many bits */
  x *= 0xff51afd7ed558ccdull;
  x ^= x >> 33;
  return x ? x : 1;
}

static int send_tx(gateway *g) {
  if (gw_udp_send(g->fd, g->tx, g->tx_len, NULL) == 0) return 0;
  /* a refused send (closed port, reported by an earlier datagram) is retried like a loss */
  return errno == ECONNREFUSED ? 0 : -1;
}

/* What receive() got. */
typedef enum {
  RX_NONE,    /* nothing within the wait */
  RX_MSG,     /* a message of this session, in g->reply */
  RX_BAD,     /* a garbled datagram or one of another version: counted */
  RX_FOREIGN, /* a message of another session: counted */
  RX_REFUSED, /* the device's port is closed (ICMP port unreachable) */
  RX_ERROR    /* a socket error: errno */
} rx_result;

/* Reads one datagram, waiting up to wait_s, into g->reply. */
static rx_result receive(gateway *g, double wait_s) {
  long n = gw_udp_recv(g->fd, g->rx, sizeof g->rx, wait_s, NULL);
  if (n == 0) return RX_NONE;
  if (n == GW_UDP_UNREADABLE) {
    g->n.malformed++;
    snprintf(g->last_problem, sizeof g->last_problem, "an empty or oversized datagram");
    return RX_BAD;
  }
  if (n < 0) return errno == ECONNREFUSED ? RX_REFUSED : RX_ERROR;
  char why[GW_WIRE_TEXT_LEN];
  gw_wire_status st =
      gw_wire_decode(&g->reply, g->rx, (size_t)n, g->rx_store, g->store_cap, why, sizeof why);
  if (st != GW_WIRE_OK) {
    if (st == GW_WIRE_VERSION_MISMATCH)
      g->n.version++;
    else
      g->n.malformed++;
    snprintf(g->last_problem, sizeof g->last_problem, "%s", why);
    return RX_BAD;
  }
  if (g->reply.session != g->session) {
    g->n.foreign++;
    if (g->reply.type == GW_MSG_ERROR) /* about a datagram of ours it could not attribute */
      snprintf(g->last_problem, sizeof g->last_problem, "device: %s", g->reply.text);
    return RX_FOREIGN;
  }
  return RX_MSG;
}

/* Sends g->tx and waits for the answer to it (a welcome for the hello, the answer to request
 * `seq`), asking again on a timeout, a NAK or a garbled datagram. */
static int exchange(gateway *g, gw_msg_type want, uint64_t seq, double timeout_s, const char *what,
                    char *err, size_t errlen) {
  double t = cfs_now_s(), deadline = t + timeout_s, interval = RESEND_FIRST_S;
  double resend_at = t + interval;
  int refused = 0, resent = 0;
  uint64_t retransmits = 0;
  g->last_problem[0] = '\0';
  if (send_tx(g) != 0) goto socket_error;
  while ((t = cfs_now_s()) < deadline) {
    int again = t >= resend_at;
    if (!again) {
      double wait = (resend_at < deadline ? resend_at : deadline) - t;
      const gw_wire_msg *r = &g->reply;
      switch (receive(g, wait)) {
      case RX_NONE:
      case RX_FOREIGN:
        continue;
      case RX_REFUSED:
        refused = 1;
        continue;
      case RX_ERROR:
        goto socket_error;
      case RX_BAD:
        again = 1;
        break; /* a garbled answer is no answer: ask again at once */
      case RX_MSG:
        if (r->type == GW_MSG_ERROR) {
          snprintf(err, errlen, "device %s refused %s: %s", g->device.text, what, r->text);
          return -1;
        }
        if (r->type == GW_MSG_NAK) {
          g->n.naks++;
          snprintf(g->last_problem, sizeof g->last_problem, "device NAK: %s", r->text);
          if (r->seq != seq) continue;
          again = 1;
        } else if (r->type == GW_MSG_WELCOME && want != GW_MSG_WELCOME) {
          g->n.duplicates++; /* the welcome to a hello that was sent again */
          continue;
        } else if (r->type != want) {
          g->n.malformed++;
          snprintf(g->last_problem, sizeof g->last_problem, "unexpected %s message",
                   gw_wire_type_name(r->type));
          continue;
        } else if (want == GW_MSG_ANSWER && r->seq != seq) {
          /* an answer to an earlier request: a copy, or one that took a longer way */
          if (gw_wire_seq_classify(&g->answered, r->seq) == GW_SEQ_DUPLICATE)
            g->n.duplicates++;
          else
            g->n.out_of_order++;
          continue;
        } else {
          if (resent) g->n.resent_answered++;
          if (want == GW_MSG_ANSWER) gw_wire_seq_accept(&g->answered, seq);
          return 0;
        }
      }
    }
    if (send_tx(g) != 0) goto socket_error;
    g->n.retransmits++;
    retransmits++;
    resent = 1;
    interval = interval * 2 < RESEND_MAX_S ? interval * 2 : RESEND_MAX_S;
    resend_at = cfs_now_s() + interval;
  }
  snprintf(err, errlen,
           "device %s did not answer %s within %.1f s (%" PRIu64 " retransmissions)%s%s%s",
           g->device.text, what, timeout_s, retransmits,
           refused ? "; its port is closed (connection refused): is the device running?" : "",
           g->last_problem[0] ? "; last bad datagram: " : "", g->last_problem);
  return -1;
socket_error:
  snprintf(err, errlen, "device %s: %s", g->device.text, strerror(errno));
  return -1;
}

static int encode_msg(gateway *g, char *err, size_t errlen) {
  char why[GW_WIRE_TEXT_LEN];
  if (gw_wire_encode(&g->msg, g->tx, sizeof g->tx, &g->tx_len, why, sizeof why) != GW_WIRE_OK) {
    snprintf(err, errlen, "cannot encode a %s for %s: %s", gw_wire_type_name(g->msg.type),
             g->device.text, why);
    return -1;
  }
  return 0;
}

/* The inputs of task k into g->msg.ports (values packed into g->tx_values). */
static void put_inputs(gateway *g, int k, const void *const *in) {
  const gw_task_shape *s = &g->shape[k];
  gw_wire_ports *p = &g->msg.ports;
  memset(p, 0, sizeof *p);
  p->n = s->n_in;
  p->n_vehicles = g->n_vehicles;
  double *v = g->tx_values;
  for (int i = 0; i < s->n_in; i++) {
    p->present[i] = 1;
    p->n_values[i] = s->in_values[i];
    p->values[i] = v;
    gw_samples_pack(s->in_type[i], in[i], g->n_vehicles, v);
    v += (size_t)s->in_values[i] * (size_t)g->n_vehicles;
  }
}

static void new_msg(gateway *g, gw_msg_type type) {
  gw_wire_msg *m = &g->msg;
  m->type = type;
  m->session = g->session;
  m->initial = 0;
  m->n_tasks = 0;
  m->n_params = 0;
  memset(&m->ports, 0, sizeof m->ports);
}

static int lockstep_step(gateway *g, int k, const cfs_step_ctx *ctx, const void *const *in,
                         void *const *out, int initial, char *err, size_t errlen) {
  const gw_task_shape *s = &g->shape[k];
  new_msg(g, GW_MSG_STEP);
  g->msg.seq = ++g->seq;
  g->msg.task = (uint32_t)k;
  g->msg.tick = ctx->tick;
  g->msg.index = ctx->index;
  g->msg.initial = initial;
  if (!initial) put_inputs(g, k, in);
  if (encode_msg(g, err, errlen) != 0) return -1;
  g->n.requests++;
  char what[160];
  snprintf(what, sizeof what, "task '%s'%s at tick %" PRId64 " (seq %" PRIu64 ")", g->task_name[k],
           initial ? " (initial)" : "", ctx->tick, g->msg.seq);
  if (exchange(g, GW_MSG_ANSWER, g->msg.seq, g->answer_timeout_s, what, err, errlen) != 0)
    return -1;
  const gw_wire_msg *r = &g->reply;
  char why[GW_WIRE_TEXT_LEN];
  if (r->task != (uint32_t)k || r->tick != ctx->tick ||
      gw_wire_ports_check(&r->ports, s->n_out, g->n_vehicles, s->out_values,
                          initial ? s->out_initial : NULL, why, sizeof why) != 0) {
    if (r->task != (uint32_t)k || r->tick != ctx->tick)
      snprintf(why, sizeof why, "it is for task %u at tick %" PRId64, r->task, r->tick);
    snprintf(err, errlen, "device %s answered %s wrongly: %s", g->device.text, what, why);
    return -1;
  }
  for (int o = 0; o < s->n_out; o++)
    if (r->ports.present[o])
      gw_samples_unpack(s->out_type[o], r->ports.values[o], g->n_vehicles, out[o]);
  g->n.answers++;
  return 0;
}

/* Real time: take every datagram that has arrived (waiting up to wait_s for the first); an
 * answer becomes the latest of its task, published from the step during which it was read. */
static int drain(gateway *g, double wait_s, char *err, size_t errlen) {
  for (;; wait_s = 0) {
    rx_result got = receive(g, wait_s);
    if (got == RX_NONE) return 0;
    if (got == RX_ERROR) {
      snprintf(err, errlen, "device %s: %s", g->device.text, strerror(errno));
      return -1;
    }
    if (got != RX_MSG) continue; /* counted and dropped: real time never asks again */
    const gw_wire_msg *r = &g->reply;
    if (r->type == GW_MSG_ERROR) {
      snprintf(err, errlen, "device %s failed: %s", g->device.text, r->text);
      return -1;
    }
    if (r->type == GW_MSG_NAK) {
      g->n.naks++; /* real time does not ask again: newer inputs follow anyway */
      continue;
    }
    if (r->type == GW_MSG_WELCOME) {
      g->n.duplicates++; /* the welcome to a hello that was sent again */
      continue;
    }
    char why[GW_WIRE_TEXT_LEN];
    if (r->type != GW_MSG_ANSWER || r->task >= (uint32_t)g->n_tasks ||
        gw_wire_ports_check(&r->ports, g->shape[r->task].n_out, g->n_vehicles,
                            g->shape[r->task].out_values, NULL, why, sizeof why) != 0) {
      g->n.malformed++;
      continue;
    }
    switch (gw_wire_seq_classify(&g->answered, r->seq)) {
    case GW_SEQ_DUPLICATE:
      g->n.duplicates++;
      continue;
    case GW_SEQ_OLD:
      g->n.out_of_order++;
      continue;
    default:
      g->n.lost += gw_wire_seq_accept(&g->answered, r->seq);
    }
    gw_latest *l = &g->latest[r->task];
    const gw_task_shape *s = &g->shape[r->task];
    for (int o = 0; o < s->n_out; o++)
      memcpy(l->values[o], r->ports.values[o],
             (size_t)s->out_values[o] * (size_t)g->n_vehicles * sizeof(double));
    l->have = 1;
    l->input_tick = r->tick;
    l->arrival_wall = cfs_now_s();
    g->n.answers++;
  }
}

static int realtime_step(gateway *g, int k, const cfs_step_ctx *ctx, const void *const *in,
                         void *const *out, char *err, size_t errlen) {
  const gw_task_shape *s = &g->shape[k];
  double now = cfs_now_s();
  double sim_s = (double)ctx->index * ctx->dt_s;
  if (!g->started) {
    g->started = 1;
    g->t0_wall = now - sim_s / g->realtime;
  }
  double behind = (now - g->t0_wall) - sim_s / g->realtime;
  if (behind > g->n.behind_max_s) g->n.behind_max_s = behind;
  if (ctx->index > 0 && g->period_ticks[k] == 0) g->period_ticks[k] = ctx->tick / ctx->index;
  if (drain(g, 0, err, errlen) != 0) return -1;
  new_msg(g, GW_MSG_INPUT);
  g->msg.seq = ++g->seq;
  g->msg.task = (uint32_t)k;
  g->msg.tick = ctx->tick;
  g->msg.index = ctx->index;
  put_inputs(g, k, in);
  if (encode_msg(g, err, errlen) != 0 || send_tx(g) != 0) {
    if (!err[0]) snprintf(err, errlen, "device %s: %s", g->device.text, strerror(errno));
    return -1;
  }
  g->n.inputs++;
  if (s->n_out == 0) return 0;
  gw_latest *l = &g->latest[k];
  /* the device's first answer is waited for (it steps as soon as inputs come), and the
   * inputs sent again meanwhile in case they were lost */
  double deadline = now + g->answer_timeout_s;
  while (!l->have) {
    if (cfs_now_s() > deadline) {
      snprintf(err, errlen,
               "device %s sent no answer to task '%s' within %.1f s of its first "
               "inputs (real time)",
               g->device.text, g->task_name[k], g->answer_timeout_s);
      return -1;
    }
    if (drain(g, RESEND_FIRST_S, err, errlen) != 0) return -1;
    if (!l->have && send_tx(g) != 0) {
      snprintf(err, errlen, "device %s: %s", g->device.text, strerror(errno));
      return -1;
    }
  }
  /* An answer that arrives within this tick belongs to it: wait for the answer to these very
   * inputs until one base tick after the step began (the tick as the gateway lives it: its
   * step starts when the inputs from the DDS side are all in, a little after the wall clock's
   * tick), or to the wall clock's end of the tick if that is later. */
  if (g->period_ticks[k] > 0) {
    double tick_s = 1.0 / ((double)g->period_ticks[k] * g->tasks_hz[k] * g->realtime);
    double tick_end = g->t0_wall + (double)(ctx->tick + 1) * tick_s, t;
    if (tick_end < now + tick_s) tick_end = now + tick_s;
    while (l->input_tick < ctx->tick && (t = cfs_now_s()) < tick_end)
      if (drain(g, tick_end - t, err, errlen) != 0) return -1;
    now = cfs_now_s();
  }
  if (now - l->arrival_wall > g->answer_timeout_s) {
    snprintf(err, errlen,
             "device %s stopped answering task '%s': the latest answer is %.1f s "
             "old (real time; tick %" PRId64 ")",
             g->device.text, g->task_name[k], now - l->arrival_wall, ctx->tick);
    return -1;
  }
  /* how old the inputs behind the published outputs are, in steps of this task */
  if (g->period_ticks[k] > 0) {
    int64_t age = (ctx->tick - l->input_tick) / g->period_ticks[k];
    g->n.age_n++;
    g->n.age_sum_steps += (double)age;
    if ((uint64_t)age > g->n.age_max_steps) g->n.age_max_steps = (uint64_t)age;
    if (age >= 1) g->n.late++;
    if (age > 2) g->n.stale++;
  }
  for (int o = 0; o < s->n_out; o++)
    gw_samples_unpack(s->out_type[o], l->values[o], g->n_vehicles, out[o]);
  return 0;
}

/* Every task's step and initial: the task's context pointer says which one it is. */
static int forward(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                   int initial, char *err, size_t errlen) {
  gateway *g = self;
  int k = *(const int *)ctx->task_ctx;
  err[0] = '\0';
  /* the initial outputs come before the run's clock starts: asked for in lockstep always */
  int rc = g->realtime > 0 && !initial ? realtime_step(g, k, ctx, in, out, err, errlen)
                                       : lockstep_step(g, k, ctx, in, out, initial, err, errlen);
  if (rc != 0) { /* the executor prints it as the service's: say who speaks */
    char why[1024];
    snprintf(why, sizeof why, "%s", err);
    snprintf(err, errlen, "gateway: %s", why);
  }
  return rc;
}

static int forward_step(void *self, const cfs_step_ctx *ctx, const void *const *in,
                        void *const *out, char *err, size_t errlen) {
  return forward(self, ctx, in, out, 0, err, errlen);
}

static int forward_initial(void *self, const cfs_step_ctx *ctx, const void *const *in,
                           void *const *out, char *err, size_t errlen) {
  return forward(self, ctx, in, out, 1, err, errlen);
}

/* The participant the gateway registers: the service's tasks, forwarding steps. Also fills
 * g->msg with the hello. */
static int build(gateway *g, const cfs_service *svc, const cfs_scenario *sc,
                 const cfs_run_params *run, cfs_participant *p, char *err, size_t errlen) {
  cfs_participant real;
  memset(&real, 0, sizeof real);
  snprintf(real.name, sizeof real.name, "%s", p->name);
  snprintf(real.role, sizeof real.role, "%s", p->role);
  real.tasks_only = 1; /* the model runs on the device */
  if (svc->create(&real, sc, run, err, errlen) != 0) {
    cfs_participant_destroy(&real);
    return -1;
  }
  p->n_tasks = real.n_tasks;
  for (int k = 0; k < real.n_tasks; k++) {
    cfs_task *t = &p->tasks[k];
    *t = real.tasks[k];
    snprintf(g->task_name[k], sizeof g->task_name[k], "%s", t->name);
    t->name = g->task_name[k];
    for (int i = 0; i < t->n_in; i++) {
      snprintf(g->in_topic[k][i], sizeof g->in_topic[k][i], "%s", t->in[i].topic);
      t->in[i].topic = g->in_topic[k][i];
      t->in[i].type = cfs_type_find(t->in[i].type) ? cfs_type_find(t->in[i].type)->name : "?";
    }
    for (int o = 0; o < t->n_out; o++) {
      snprintf(g->out_topic[k][o], sizeof g->out_topic[k][o], "%s", t->out[o].topic);
      t->out[o].topic = g->out_topic[k][o];
      t->out[o].type = cfs_type_find(t->out[o].type) ? cfs_type_find(t->out[o].type)->name : "?";
    }
    g->tasks_hz[k] = t->rate_hz;
    g->task_index[k] = k;
    t->task_ctx = &g->task_index[k];
    t->step = forward_step;
    t->initial = real.tasks[k].initial ? forward_initial : NULL;
  }
  cfs_participant_destroy(&real);
  g->n_tasks = p->n_tasks;
  if (gw_task_shapes(p, g->shape, err, errlen) != 0) return -1;
  /* scratch for one message's samples, and the latest answers of real time */
  size_t most = (size_t)GW_WIRE_MAX_PORTS * GW_WIRE_MAX_VALUES * (size_t)g->n_vehicles;
  g->store_cap = most;
  g->tx_values = calloc(most, sizeof(double));
  g->rx_store = calloc(most, sizeof(double));
  if (!g->tx_values || !g->rx_store) return cfs_service_oom(err, errlen);
  for (int k = 0; k < g->n_tasks; k++)
    for (int o = 0; o < g->shape[k].n_out; o++) {
      g->latest[k].values[o] =
          calloc((size_t)g->shape[k].out_values[o] * (size_t)g->n_vehicles, sizeof(double));
      if (!g->latest[k].values[o]) return cfs_service_oom(err, errlen);
    }
  new_msg(g, GW_MSG_HELLO);
  snprintf(g->msg.role, sizeof g->msg.role, "%s", g->role);
  g->msg.vehicles = (uint32_t)g->n_vehicles;
  g->msg.realtime = g->realtime;
  gw_task_describe(p, &g->msg);
  if (gw_service_params(svc, sc, &g->msg, err, errlen) != 0) return -1;
  p->self = g;
  return 0;
}

static void gateway_free(gateway *g) {
  if (!g) return;
  if (g->fd >= 0) close(g->fd);
  free(g->tx_values);
  free(g->rx_store);
  for (int k = 0; k < CFS_MAX_TASKS; k++)
    for (int o = 0; o < CFS_MAX_TASK_PORTS; o++)
      free(g->latest[k].values[o]);
  free(g);
}

/* The counts of the run, one line on stderr. */
static void print_counts(const gateway *g, const char *name) {
  const gw_counts *n = &g->n;
  if (g->realtime > 0) {
    fprintf(stderr,
            ME " (%s -> %s, real time x%g): %" PRIu64 " inputs sent, %" PRIu64 " answers (%" PRIu64
               " lost); outputs from late answers %" PRIu64
               " (of which stale, inputs > 2 steps old, %" PRIu64
               "), input age mean %.2f max %" PRIu64 " steps; malformed %" PRIu64
               ", version %" PRIu64 ", foreign %" PRIu64 ", duplicate %" PRIu64
               ", out-of-order %" PRIu64 ", naks %" PRIu64
               "; behind the wall clock at most %.1f ms\n",
            name, g->device.text, g->realtime, n->inputs, n->answers, n->lost, n->late, n->stale,
            n->age_n ? n->age_sum_steps / (double)n->age_n : 0.0, n->age_max_steps, n->malformed,
            n->version, n->foreign, n->duplicates, n->out_of_order, n->naks, 1e3 * n->behind_max_s);
    return;
  }
  fprintf(stderr,
          ME " (%s -> %s, lockstep): %" PRIu64 " requests, %" PRIu64
             " answered; retransmitted %" PRIu64 ", late (answered after a retransmission) %" PRIu64
             ", malformed %" PRIu64 ", version %" PRIu64 ", foreign %" PRIu64 ", duplicate %" PRIu64
             ", out-of-order %" PRIu64 ", naks %" PRIu64 "\n",
          name, g->device.text, n->requests, n->answers, n->retransmits, n->resent_answered,
          n->malformed, n->version, n->foreign, n->duplicates, n->out_of_order, n->naks);
}

int main(int argc, char **argv) {
  const char *name = NULL, *role = NULL, *device = NULL;
  const cfs_cli_option own[] = {{"name", 1, &name}, {"role", 1, &role}, {"device", 1, &device}};
  const cfs_cli cli = {
      ME,
      "--role ROLE --scenario NAME|FILE [--set key=value]... [--name NAME]\n"
      "                     [--device udp://A.B.C.D:PORT]\n"
      "  Registers as the ROLE participant of a cfsim run and forwards its steps to a device\n"
      "  (cfsim-device, or a board) speaking the wire format of WIRE.md. The device address\n"
      "  defaults to run.gateway_device; run.realtime > 0 selects real-time mode.\n",
      own, 3, 0};
  cfs_scenario sc;
  int parsed = cfs_cli_parse(&cli, argc, argv, &sc, NULL);
  if (parsed >= 0) return parsed;
  const cfs_service *svc = role ? cfs_service_find(role) : NULL;
  if (!svc) {
    if (!role)
      cfs_cli_usage(&cli);
    else
      fprintf(stderr,
              ME ": no service has the role '%s' (physics, controller, sensors, estimator, "
                 "odemodel, trajectory)\n",
              role);
    cfs_scenario_free(&sc);
    return CFS_EXIT_USAGE;
  }
  char err[1024];
  int rc = CFS_EXIT_USAGE;
  gateway *g = calloc(1, sizeof *g);
  cfs_participant p;
  memset(&p, 0, sizeof p);
  cfs_run_params run;
  if (!g) {
    snprintf(err, sizeof err, "out of memory");
    goto fail;
  }
  g->fd = -1;
  if (cfs_run_params_load(&sc, &run, err, sizeof err) != 0) goto fail;
  if (!device) device = run.gateway_device;
  if (!device[0]) {
    snprintf(err, sizeof err, "no device: give --device udp://A.B.C.D:PORT or run.gateway_device");
    goto fail;
  }
  if (gw_udp_parse(device, &g->device, err, sizeof err) != 0) goto fail;
  snprintf(g->role, sizeof g->role, "%s", role);
  snprintf(p.name, sizeof p.name, "%s", name ? name : role);
  snprintf(p.role, sizeof p.role, "%s", role);
  g->n_vehicles = (int)run.vehicles;
  g->realtime = run.realtime;
  /* a step waits on the device: in the main thread, not in DDS's receive thread (listener) */
  run.exec = CFS_EXEC_WAITSET;
  /* give up on the device before the time-master gives up on us, so the message names it */
  g->answer_timeout_s = run.stall_timeout_s / 2;
  g->hello_timeout_s = run.start_timeout_s / 2;
  g->session = new_session_id();
  if (build(g, svc, &sc, &run, &p, err, sizeof err) != 0) goto fail;
  if ((g->fd = gw_udp_connect(&g->device, err, sizeof err)) < 0) goto fail;
  char what[96];
  snprintf(what, sizeof what, "the session (hello for the %s)", role);
  if (encode_msg(g, err, sizeof err) != 0 ||
      exchange(g, GW_MSG_WELCOME, 0, g->hello_timeout_s, what, err, sizeof err) != 0) {
    rc = CFS_EXIT_ERROR;
    goto fail;
  }
  uint64_t digest = cfs_scenario_digest(&sc);
  cfs_scenario_free(&sc);
  rc = cfs_exec_dds(&p, &run, digest, CFS_TYPE_HASH, NULL);
  new_msg(g, GW_MSG_BYE); /* best effort: the device ends the session */
  if (encode_msg(g, err, sizeof err) == 0) (void)send_tx(g);
  print_counts(g, p.name);
  gateway_free(g);
  return rc;
fail:
  fprintf(stderr, ME " (%s): %s\n", name ? name : role, err);
  cfs_scenario_free(&sc);
  gateway_free(g);
  return rc;
}
