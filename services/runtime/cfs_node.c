/* cfs_node: the DDS side of a participant (registration, Start, grants, stamped inputs). */
#include "cfs_node.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cfs_build.h"
#include "cfs_qos.h"
#include "cfs_sched.h"
#include "cfs_time.h"

#define MAX_PORTS 32
#define TAKE_BATCH 64

/* Samples of one reader and one vehicle, in stamp order (a producer writes in tick order). */
typedef struct {
  char *buf;
  int64_t *stamps;
  size_t head, count, cap, size;
} ring;

#define MAX_PUBLICATIONS 8

typedef struct {
  char topic[64];
  const cfs_type_info *type;
  dds_entity_t reader, cond; /* created by cfs_node_ready, on the stream Start chose */
  int log_stream;            /* the recorder's: read the topic's log stream */
  uint32_t read_rate_hz;     /* the rate it is read at (0: every sample) */
  int rate_set;
  ring *rings; /* per vehicle */
  int64_t period;
  uint32_t expect_writers;
  char writer[64]; /* the participant Start assigned the topic to */
  /* publications seen, and whether they belong to that participant */
  dds_instance_handle_t pub[MAX_PUBLICATIONS];
  int pub_ok[MAX_PUBLICATIONS], n_pub;
  uint32_t end_marker; /* the latest episode whose end-of-previous-episode marker arrived */
} in_port;

/* Why a sample was refused, counted per reason. */
enum { REJECT_FOREIGN, REJECT_VEHICLE, REJECT_STAMP, REJECT_AHEAD, REJECT_VALUE, REJECT_N };
static const char *const reject_names[REJECT_N] = {
    "from a participant that does not own the topic", "for a vehicle not in this run",
    "stamped off its producer's grid or not after the last one", "stamped ahead of the grant",
    "with a NaN, infinite or out-of-range value"};

typedef struct {
  char topic[64];
  const cfs_type_info *type;
  dds_entity_t writer;
  dds_entity_t log_writer; /* the same samples to the recorder, batched (0: not recording) */
  /* thinned streams for slower readers: every k-th period's sample (stamp % modulus == 0) */
  dds_entity_t thin_writer[CFS_MAX_THINNED];
  int64_t thin_modulus[CFS_MAX_THINNED];
  uint32_t thin_readers[CFS_MAX_THINNED];
  int n_thin;
  uint32_t rate_hz;
  int offset_periods;
  uint32_t expect_readers;
  /* the DDS writers (bit 0 live, 1 log, 2+j thinned j) the sample being written still has to
   * go to: a non-blocking write that found a full history leaves the rest for a retry */
  unsigned todo;
} out_port;

typedef struct {
  char name[80];
  dds_entity_t topic;
} topic_cache;

struct cfs_node {
  cfs_node_config cfg;
  char name[64], role[32];
  int n_vehicles;
  dds_entity_t dp, ws;
  dds_entity_t w_reg, w_prog;
  dds_entity_t r_start, r_grant, r_stop, r_abort, r_reset;
  dds_entity_t c_grant, c_stop, c_abort, c_reset, c_grant_status;
  dds_entity_t w_request; /* episode requests: created by the first cfs_node_request_episode */
  /* arrivals -> a signal to the event-driven loop's stepping thread (never a step) */
  dds_listener_t *listener, *grant_listener;
  void (*on_data)(void *arg);
  void *on_data_arg;
  in_port in[MAX_PORTS];
  int n_in;
  out_port out[MAX_PORTS];
  int n_out;
  topic_cache topics[MAX_PORTS + 8];
  int n_topics;
  uint32_t rates[16];
  int n_rates;
  int read_all;
  cfs_start_info start;
  int started;
  int64_t horizon;          /* granted: steps at tick <= horizon may run */
  int64_t reported;         /* last progress published */
  double reported_wall;     /* when (a waiting participant repeats it, see CFS_WAITING_REPORT_S) */
  int64_t report_every;     /* publish progress at least this often (ticks) */
  int master_alive;         /* grant writer seen alive */
  double master_lost_since; /* its liveliness lapsed at (0: alive) */
  int stopped, aborted;
  char reason[512];
  double wait_timeout_s;
  uint64_t dropped; /* samples refused (unknown vehicle, stamp out of order) */
  uint64_t rejected[REJECT_N];
  int bad_input;    /* an invalid sample from a topic's owner (abort policy) */
  int64_t stepping; /* tick of the step being prepared (for a precise progress report) */
  uint32_t episode; /* the episode being stepped */
  /* the reset the time-master announced for episode reset.episode (reset_phase 0: none) */
  int reset_phase;
  void *marker; /* a zeroed sample buffer for end-of-episode markers */
  cfs_episode reset;
  uint64_t reset_digest;
};

/* ---- small helpers ------------------------------------------------------------------------ */

static int dds_fail(char *err, size_t errlen, const char *what, dds_return_t rc) {
  snprintf(err, errlen, "%s: %s", what, dds_strretcode(rc));
  return -1;
}

/* An endpoint the DDS Security permissions refuse (--secure) says so, naming the participant. */
static int endpoint_fail(const cfs_node *n, char *err, size_t errlen, const char *topic,
                         const char *what, dds_return_t rc) {
  if (rc == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
    snprintf(err, errlen,
             "%s '%s': not allowed by security: the permissions of participant '%s' (role "
             "%s) do not grant it",
             what, topic, n->name, n->role);
  else
    snprintf(err, errlen, "%s '%s': %s", what, topic, dds_strretcode(rc));
  return -1;
}

/* While the participant is created, Cyclone's log messages pass through here: all go to stderr
 * as usual and the first error is kept (it says why, e.g. a refused certificate), except
 * "Remote secure participant ... not allowed": under DDS Security, Cyclone receives before the
 * local participant exists and drops the announcements of that moment, with this warning; the
 * next announcement matches (qos/secure/README.md). Once the participant exists, the warning
 * is Cyclone's again. */
typedef struct {
  char first_error[512];
} dds_error_capture;

static void capture_error(void *arg, const dds_log_data_t *d) {
  dds_error_capture *c = arg;
  char text[256]; /* the message has a size, not necessarily a terminating NUL */
  snprintf(text, sizeof text, "%.*s", (int)d->size, d->message);
  int error = (d->priority & (DDS_LC_ERROR | DDS_LC_FATAL)) != 0;
  if (!error && strstr(text, "Remote secure participant ") && strstr(text, " not allowed")) return;
  /* everything else still reaches stderr as Cyclone would print it ("unknown address", ...) */
  fprintf(stderr, "%.*s%s", (int)d->size, d->message,
          d->size && d->message[d->size - 1] == '\n' ? "" : "\n");
  if (!error || c->first_error[0]) return;
  snprintf(c->first_error, sizeof c->first_error, "%.*s", (int)d->size, d->message);
  for (char *p = c->first_error; *p; p++)
    if (*p == '\n') *p = ' ';
  size_t len = strlen(c->first_error);
  while (len && c->first_error[len - 1] == ' ')
    c->first_error[--len] = '\0';
}

dds_entity_t cfs_dds_participant(char *err, size_t errlen) {
  dds_error_capture capture = {{0}};
  dds_set_log_sink(capture_error, &capture);
  dds_entity_t dp = dds_create_participant(DDS_DOMAIN_DEFAULT, NULL, NULL);
  dds_set_log_sink(NULL, NULL);
  if (dp < 0) {
    const char *uri = getenv("CYCLONEDDS_URI");
    snprintf(err, errlen, "cannot create the DDS participant: %s%s%s (CYCLONEDDS_URI=%s)",
             dds_strretcode(dp), capture.first_error[0] ? ": Cyclone: " : "", capture.first_error,
             uri ? uri : "unset");
  }
  return dp;
}

static dds_entity_t get_topic(cfs_node *n, const char *name, const dds_topic_descriptor_t *desc,
                              char *err, size_t errlen) {
  char full[80];
  snprintf(full, sizeof full, "cfsim_%s", name);
  for (int i = 0; i < n->n_topics; i++)
    if (strcmp(n->topics[i].name, full) == 0) return n->topics[i].topic;
  if (n->n_topics == (int)(sizeof n->topics / sizeof n->topics[0])) {
    snprintf(err, errlen, "too many topics");
    return -1;
  }
  dds_entity_t t = dds_create_topic(n->dp, desc, full, NULL, NULL);
  if (t < 0) {
    endpoint_fail(n, err, errlen, full, "topic", t);
    return -1;
  }
  snprintf(n->topics[n->n_topics].name, sizeof n->topics[0].name, "%s", full);
  n->topics[n->n_topics++].topic = t;
  return t;
}

/* The log stream of a data topic: state (DDS cfsim_state) -> log_state (cfsim_log_state). The
 * recorder reads it instead of the live topic; its writer sends only when its participant
 * reports progress, so the recorder costs a packet per writer and half window instead of one per
 * sample. */
static void log_topic_name(const char *topic, char *out, size_t outlen) {
  snprintf(out, outlen, "log_%s", topic);
}

/* A thinned stream of a data topic: every k-th sample of state on state_every<k>. */
static void thin_topic_name(const char *topic, uint32_t k, char *out, size_t outlen) {
  snprintf(out, outlen, "%s_every%u", topic, k);
}

static dds_entity_t control_endpoint(cfs_node *n, const char *name,
                                     const dds_topic_descriptor_t *desc, int writer, char *err,
                                     size_t errlen) {
  dds_entity_t t = get_topic(n, name, desc, err, errlen);
  if (t < 0) return -1;
  dds_qos_t *q = cfs_qos_control(n->cfg.run->lease_s);
  dds_entity_t e =
      writer ? dds_create_writer(n->dp, t, q, NULL) : dds_create_reader(n->dp, t, q, NULL);
  dds_delete_qos(q);
  if (e < 0) {
    endpoint_fail(n, err, errlen, name, writer ? "writer of" : "reader of", e);
    return -1;
  }
  return e;
}

static dds_entity_t attach_read_cond(cfs_node *n, dds_entity_t reader, char *err, size_t errlen) {
  dds_entity_t c = dds_create_readcondition(reader, DDS_ANY_STATE);
  if (c < 0) return dds_fail(err, errlen, "read condition", c);
  dds_return_t rc = dds_waitset_attach(n->ws, c, c);
  if (rc < 0) return dds_fail(err, errlen, "waitset attach", rc);
  return c;
}

/* ---- rings -------------------------------------------------------------------------------- */

static int ring_push(ring *r, int64_t stamp, const void *sample) {
  if (r->count && r->stamps[(r->head + r->count - 1) % r->cap] >= stamp) return -1;
  if (r->count == r->cap) {
    size_t cap = r->cap ? 2 * r->cap : 16;
    char *buf = malloc(cap * r->size);
    int64_t *st = malloc(cap * sizeof *st);
    if (!buf || !st) {
      free(buf);
      free(st);
      return -2;
    }
    for (size_t i = 0; i < r->count; i++) {
      size_t j = (r->head + i) % (r->cap ? r->cap : 1);
      memcpy(buf + i * r->size, r->buf + j * r->size, r->size);
      st[i] = r->stamps[j];
    }
    free(r->buf);
    free(r->stamps);
    r->buf = buf;
    r->stamps = st;
    r->head = 0;
    r->cap = cap;
  }
  size_t j = (r->head + r->count) % r->cap;
  memcpy(r->buf + j * r->size, sample, r->size);
  r->stamps[j] = stamp;
  r->count++;
  return 0;
}

/* 1: sample with stamp found (copied), 0: not yet, -1: it was skipped (a later one is there). */
static int ring_get(ring *r, int64_t stamp, void *out, int64_t *next) {
  while (r->count && r->stamps[r->head] < stamp) {
    r->head = (r->head + 1) % r->cap;
    r->count--;
  }
  if (!r->count) return 0;
  if (r->stamps[r->head] != stamp) {
    *next = r->stamps[r->head];
    return -1;
  }
  memcpy(out, r->buf + r->head * r->size, r->size);
  return 1;
}

/* ---- draining readers --------------------------------------------------------------------- */

/* Does a publication belong to the topic's owner? Its writer carries the owner's name as user
 * data (cfs_qos_data). Answers are cached per publication. */
static int owner_of(in_port *p, dds_instance_handle_t h) {
  int ok = 0;
  dds_builtintopic_endpoint_t *ep = dds_get_matched_publication_data(p->reader, h);
  if (ep) {
    void *ud = NULL;
    size_t sz = 0;
    ok = p->writer[0] && dds_qget_userdata(ep->qos, &ud, &sz) && sz == strlen(p->writer) &&
         memcmp(ud, p->writer, sz) == 0;
    dds_free(ud);
    dds_builtintopic_free_endpoint(ep);
  }
  return ok;
}

static void remember_publication(in_port *p, dds_instance_handle_t h, int ok) {
  for (int i = 0; i < p->n_pub; i++)
    if (p->pub[i] == h) {
      p->pub_ok[i] = ok;
      return;
    }
  if (p->n_pub < MAX_PUBLICATIONS) {
    p->pub[p->n_pub] = h;
    p->pub_ok[p->n_pub++] = ok;
  }
}

/* The owner's publications are learnt when everything matched (cfs_node_ready), before any
 * data flows; a publication seen later is asked about once. */
static int publication_owned(in_port *p, dds_instance_handle_t h) {
  for (int i = 0; i < p->n_pub; i++)
    if (p->pub[i] == h) return p->pub_ok[i];
  /* a writer that appears after the run started is never the owner, even under its name (a
   * second process started with the same name must not feed this run) */
  remember_publication(p, h, 0);
  return 0;
}

static int learn_owner(in_port *p, char *err, size_t errlen) {
  dds_instance_handle_t hs[MAX_PUBLICATIONS];
  dds_return_t n = dds_get_matched_publications(p->reader, hs, MAX_PUBLICATIONS);
  int owned = 0;
  for (int i = 0; i < n && i < MAX_PUBLICATIONS; i++) {
    int ok = owner_of(p, hs[i]);
    remember_publication(p, hs[i], ok);
    owned += ok;
  }
  if (owned == 0) {
    snprintf(err, errlen, "topic '%s': none of its %d writers belongs to '%s', its owner", p->topic,
             (int)n, p->writer);
    return -1;
  }
  return 0;
}

static void reject(cfs_node *n, in_port *p, int reason, uint32_t vehicle, int64_t stamp,
                   const char *detail) {
  if (n->rejected[reason]++ == 0) /* the first of each kind is reported, all are counted */
    fprintf(stderr, "cfsim-%s (%s): refused a '%s' sample %s (vehicle %u, tick %lld)%s%s\n",
            n->role, n->name, p->topic, reject_names[reason], vehicle, (long long)stamp,
            detail ? ": " : "", detail ? detail : "");
  if (reason != REJECT_FOREIGN && n->cfg.run->bad_input == CFS_BAD_INPUT_ABORT && !n->bad_input) {
    n->bad_input = 1;
    snprintf(n->reason, sizeof n->reason,
             "invalid input: a '%s' sample %s (vehicle %u, tick "
             "%lld)%s%s; set run.bad_input=drop to go on",
             p->topic, reject_names[reason], vehicle, (long long)stamp, detail ? ": " : "",
             detail ? detail : "");
  }
}

/* Validate and keep one sample: owner, vehicle, stamp on the grid and not ahead of what the
 * grant allows, every value finite and in range. */
static void accept_sample(cfs_node *n, in_port *p, const void *s, dds_instance_handle_t pub) {
  uint32_t v = cfs_sample_vehicle(p->type, s);
  int64_t stamp = cfs_sample_tick(p->type, s);
  char why[160];
  if (!publication_owned(p, pub)) return reject(n, p, REJECT_FOREIGN, v, stamp, NULL);
  if (stamp < 0 && v == 0 && -stamp == (int64_t)n->episode + 1) {
    p->end_marker = (uint32_t)-stamp; /* the owner's last sample of this episode came before */
    return;
  }
  if ((int)v >= n->n_vehicles) return reject(n, p, REJECT_VEHICLE, v, stamp, NULL);
  if (stamp < 0 || (p->period > 0 && stamp % p->period != 0))
    return reject(n, p, REJECT_STAMP, v, stamp, NULL);
  /* a producer steps at most at the horizon it was granted, which may be ahead of ours by a
   * window, and stamps its output at most one period later */
  int64_t limit = (n->horizon < 0 ? 0 : n->horizon) + 2 * n->start.window_ticks + 2 * p->period;
  if (p->period > 0 && stamp > limit) return reject(n, p, REJECT_AHEAD, v, stamp, NULL);
  if (cfs_sample_check(p->type, s, why, sizeof why) != 0)
    return reject(n, p, REJECT_VALUE, v, stamp, why);
  int rc = ring_push(&p->rings[v], stamp, s);
  if (rc == -1) return reject(n, p, REJECT_STAMP, v, stamp, "duplicate or out of order");
  if (rc != 0) n->dropped++;
}

static int drain_data(cfs_node *n, in_port *p) {
  void *samples[TAKE_BATCH];
  dds_sample_info_t infos[TAKE_BATCH];
  /* until Start named the topic's owner nothing can be judged: leave samples in the reader */
  if (!p->writer[0] || p->reader <= 0) return 0;
  for (;;) {
    samples[0] = NULL;
    dds_return_t got = dds_take(p->reader, samples, infos, TAKE_BATCH, TAKE_BATCH);
    if (got < 0) return -1;
    for (int i = 0; i < got; i++)
      if (infos[i].valid_data) accept_sample(n, p, samples[i], infos[i].publication_handle);
    dds_return_loan(p->reader, samples, got);
    if (got < TAKE_BATCH) return 0;
  }
}

/* A Reset for the next episode: remember it (phase 1 before 2; a repeat changes nothing). */
static void take_reset(cfs_node *n, const cfsim_Reset *r) {
  if (r->episode != n->episode + 1 || n->reset_phase) return;
  cfs_episode *e = &n->reset;
  memset(e, 0, sizeof *e);
  e->episode = r->episode;
  e->end_tick = r->end_tick;
  e->finish = r->finish;
  e->seed = r->seed;
  for (uint32_t i = 0; i < r->settings._length && i < CFS_EPISODE_MAX_SETTINGS; i++)
    snprintf(e->settings[e->n_settings++], CFS_EPISODE_SETTING_LEN, "%s", r->settings._buffer[i]);
  n->reset_digest = r->config_digest;
  n->reset_phase = 1;
}

void cfs_node_drain_control(cfs_node *n) {
  void *s[1] = {NULL};
  dds_sample_info_t info;
  while (dds_take(n->r_grant, s, &info, 1, 1) > 0) {
    if (info.valid_data) {
      const cfsim_Grant *g = s[0];
      if (g->episode == n->episode && g->horizon > n->horizon) n->horizon = g->horizon;
    }
    dds_return_loan(n->r_grant, s, 1);
    s[0] = NULL;
  }
  while (dds_take(n->r_stop, s, &info, 1, 1) > 0) {
    if (info.valid_data && !n->aborted) {
      const cfsim_Stop *st = s[0];
      n->stopped = 1;
      snprintf(n->reason, sizeof n->reason, "%s", st->reason);
    }
    dds_return_loan(n->r_stop, s, 1);
    s[0] = NULL;
  }
  while (dds_take(n->r_abort, s, &info, 1, 1) > 0) {
    if (info.valid_data) {
      const cfsim_Abort *a = s[0];
      n->aborted = 1;
      snprintf(n->reason, sizeof n->reason, "run aborted at tick %lld: %s%s%s", (long long)a->tick,
               a->participant[0] ? a->participant : "", a->participant[0] ? ": " : "", a->reason);
    }
    dds_return_loan(n->r_abort, s, 1);
    s[0] = NULL;
  }
  while (dds_take(n->r_reset, s, &info, 1, 1) > 0) {
    if (info.valid_data) take_reset(n, s[0]);
    dds_return_loan(n->r_reset, s, 1);
    s[0] = NULL;
  }
  /* the master is lost once its lease stayed lapsed for the confirmation time (cfs_run.h) */
  dds_liveliness_changed_status_t lc;
  if (dds_get_liveliness_changed_status(n->r_grant, &lc) == 0) {
    double confirm_s = n->cfg.run->lease_s > CFS_LIVELINESS_CONFIRM_S ? n->cfg.run->lease_s
                                                                      : CFS_LIVELINESS_CONFIRM_S;
    if (lc.alive_count > 0) {
      n->master_alive = 1;
      n->master_lost_since = 0;
    } else if (n->master_alive && !n->stopped && !n->aborted) {
      double now = cfs_now_s();
      if (n->master_lost_since == 0) n->master_lost_since = now;
      if (now - n->master_lost_since >= confirm_s) {
        n->aborted = 1;
        snprintf(n->reason, sizeof n->reason, "lost the time-master (liveliness)");
      }
    }
  }
}

/* Wait up to timeout for anything, then take everything that arrived. */
static int pump(cfs_node *n, dds_duration_t timeout) {
  dds_attach_t trig[MAX_PORTS + 8];
  dds_return_t rc = dds_waitset_wait(n->ws, trig, MAX_PORTS + 8, timeout);
  if (rc < 0) return -1;
  cfs_node_drain_control(n);
  for (int i = 0; i < n->n_in; i++)
    if (drain_data(n, &n->in[i]) < 0) return -1;
  return 0;
}

/* ---- lifecycle ---------------------------------------------------------------------------- */

cfs_node *cfs_node_create(const cfs_node_config *cfg, char *err, size_t errlen) {
  cfs_node *n = calloc(1, sizeof *n);
  if (!n) {
    snprintf(err, errlen, "out of memory");
    return NULL;
  }
  n->cfg = *cfg;
  snprintf(n->name, sizeof n->name, "%s", cfg->name);
  snprintf(n->role, sizeof n->role, "%s", cfg->role);
  n->n_vehicles = (int)cfg->run->vehicles;
  n->horizon = -1;
  n->reported = -2;
  n->wait_timeout_s = cfg->run->stall_timeout_s + 5.0;
  n->dp = cfs_dds_participant(err, errlen);
  if (n->dp < 0) {
    free(n);
    return NULL;
  }
  n->ws = dds_create_waitset(n->dp);
  if (n->ws < 0 ||
      (n->w_reg = control_endpoint(n, "registration", &cfsim_Registration_desc, 1, err, errlen)) <
          0 ||
      (n->w_prog = control_endpoint(n, "progress", &cfsim_Progress_desc, 1, err, errlen)) < 0 ||
      (n->r_start = control_endpoint(n, "start", &cfsim_Start_desc, 0, err, errlen)) < 0 ||
      (n->r_grant = control_endpoint(n, "grant", &cfsim_Grant_desc, 0, err, errlen)) < 0 ||
      (n->r_stop = control_endpoint(n, "stop", &cfsim_Stop_desc, 0, err, errlen)) < 0 ||
      (n->r_abort = control_endpoint(n, "abort", &cfsim_Abort_desc, 0, err, errlen)) < 0 ||
      (n->r_reset = control_endpoint(n, "reset", &cfsim_Reset_desc, 0, err, errlen)) < 0 ||
      (n->c_grant = attach_read_cond(n, n->r_grant, err, errlen)) < 0 ||
      (n->c_stop = attach_read_cond(n, n->r_stop, err, errlen)) < 0 ||
      (n->c_abort = attach_read_cond(n, n->r_abort, err, errlen)) < 0 ||
      (n->c_reset = attach_read_cond(n, n->r_reset, err, errlen)) < 0) {
    cfs_node_destroy(n);
    return NULL;
  }
  /* wake on master liveliness changes too */
  dds_set_status_mask(n->r_grant, DDS_LIVELINESS_CHANGED_STATUS | DDS_DATA_AVAILABLE_STATUS);
  n->c_grant_status = n->r_grant;
  dds_waitset_attach(n->ws, n->r_grant, n->r_grant);
  return n;
}

void cfs_node_destroy(cfs_node *n) {
  if (!n) return;
  for (int r = 0; r < REJECT_N; r++)
    if (n->rejected[r])
      fprintf(stderr, "cfsim-%s (%s): refused %llu samples %s\n", n->role, n->name,
              (unsigned long long)n->rejected[r], reject_names[r]);
  cfs_node_detach_listener(n);
  for (int i = 0; i < n->n_in; i++) {
    for (int v = 0; n->in[i].rings && v < n->n_vehicles; v++) {
      free(n->in[i].rings[v].buf);
      free(n->in[i].rings[v].stamps);
    }
    free(n->in[i].rings);
  }
  if (n->dp > 0) dds_delete(n->dp);
  free(n->marker);
  free(n);
}

static int add_reader(cfs_node *n, const char *topic, const char *type, int log_stream, char *err,
                      size_t errlen) {
  const cfs_type_info *ti = cfs_type_find(type);
  if (!ti) {
    snprintf(err, errlen, "topic '%s': unknown type '%s'", topic, type);
    return -1;
  }
  if (n->n_in == MAX_PORTS) {
    snprintf(err, errlen, "too many inputs");
    return -1;
  }
  in_port *p = &n->in[n->n_in];
  memset(p, 0, sizeof *p);
  snprintf(p->topic, sizeof p->topic, "%s", topic);
  p->type = ti;
  p->log_stream = log_stream;
  p->rings = calloc((size_t)n->n_vehicles, sizeof *p->rings);
  if (!p->rings) {
    snprintf(err, errlen, "out of memory");
    return -1;
  }
  for (int v = 0; v < n->n_vehicles; v++)
    p->rings[v].size = ti->size;
  return n->n_in++;
}

void cfs_node_set_read_rate(cfs_node *n, int reader, uint32_t rate_hz) {
  in_port *p = &n->in[reader];
  if (!p->rate_set)
    p->read_rate_hz = rate_hz;
  else if (p->read_rate_hz != rate_hz)
    p->read_rate_hz = 0; /* read by two tasks at different rates: it needs every sample */
  p->rate_set = 1;
}

/* The DDS reader of an input, on the stream Start chose for it: the topic, its log stream (the
 * recorder), or a thinned stream (every k-th sample, for a reader at 1/k of the rate). Created
 * only now, so no writer ever counts a reader that is about to go. */
static int create_port_reader(cfs_node *n, in_port *p, const cfs_topic_info *ti, char *err,
                              size_t errlen) {
  char name[96];
  snprintf(name, sizeof name, "%s", p->topic);
  p->period = ti->period_ticks;
  if (p->log_stream) {
    log_topic_name(p->topic, name, sizeof name);
  } else if (p->read_rate_hz > 0) {
    uint32_t k = cfs_thinning(ti->period_ticks, n->start.base_rate_hz, p->read_rate_hz);
    int offered = 0;
    for (int j = 0; j < ti->n_thinned; j++)
      offered |= ti->thinned[j] == k;
    if (k > 1 && offered) {
      thin_topic_name(p->topic, k, name, sizeof name);
      p->period = ti->period_ticks * k;
    }
  }
  dds_entity_t t = get_topic(n, name, p->type->desc, err, errlen);
  if (t < 0) return -1;
  dds_qos_t *q = cfs_qos_data(n->cfg.run->lease_s, n->name, 0);
  p->reader = dds_create_reader(n->dp, t, q, NULL);
  dds_delete_qos(q);
  if (p->reader < 0) return endpoint_fail(n, err, errlen, name, "reader of", p->reader);
  if ((p->cond = attach_read_cond(n, p->reader, err, errlen)) < 0) return -1;
  return 0;
}

/* The thinned streams Start asks this writer for. */
static int create_thin_writers(cfs_node *n, out_port *p, const cfs_topic_info *ti, char *err,
                               size_t errlen) {
  for (int j = 0; j < ti->n_thinned && p->n_thin < CFS_MAX_THINNED; j++) {
    char name[96];
    thin_topic_name(p->topic, ti->thinned[j], name, sizeof name);
    dds_entity_t t = get_topic(n, name, p->type->desc, err, errlen);
    if (t < 0) return -1;
    dds_qos_t *q = cfs_qos_data(n->cfg.run->lease_s, n->name, 1);
    dds_entity_t w = dds_create_writer(n->dp, t, q, NULL);
    dds_delete_qos(q);
    if (w < 0) return endpoint_fail(n, err, errlen, name, "writer of", w);
    p->thin_writer[p->n_thin] = w;
    p->thin_modulus[p->n_thin] = ti->period_ticks * ti->thinned[j];
    p->thin_readers[p->n_thin++] = ti->thinned_readers[j];
  }
  return 0;
}

int cfs_node_add_reader(cfs_node *n, const char *topic, const char *type, char *err,
                        size_t errlen) {
  return add_reader(n, topic, type, 0, err, errlen);
}

int cfs_node_add_log_reader(cfs_node *n, const char *topic, const char *type, char *err,
                            size_t errlen) {
  return add_reader(n, topic, type, 1, err, errlen);
}

int cfs_node_add_writer(cfs_node *n, const char *topic, const char *type, uint32_t rate_hz,
                        int offset_periods, char *err, size_t errlen) {
  const cfs_type_info *ti = cfs_type_find(type);
  if (!ti) {
    snprintf(err, errlen, "topic '%s': unknown type '%s'", topic, type);
    return -1;
  }
  if (n->n_out == MAX_PORTS) {
    snprintf(err, errlen, "too many outputs");
    return -1;
  }
  dds_entity_t t = get_topic(n, topic, ti->desc, err, errlen);
  if (t < 0) return -1;
  out_port *p = &n->out[n->n_out];
  memset(p, 0, sizeof *p);
  snprintf(p->topic, sizeof p->topic, "%s", topic);
  p->type = ti;
  p->rate_hz = rate_hz;
  p->offset_periods = offset_periods;
  dds_qos_t *q = cfs_qos_data(n->cfg.run->lease_s, n->name, 1);
  p->writer = dds_create_writer(n->dp, t, q, NULL);
  if (p->writer >= 0 && n->cfg.run->record) {
    char log_topic[96];
    log_topic_name(topic, log_topic, sizeof log_topic);
    dds_entity_t lt = get_topic(n, log_topic, ti->desc, err, errlen);
    if (lt < 0) {
      dds_delete_qos(q);
      return -1;
    }
    p->log_writer = dds_create_writer(n->dp, lt, q, NULL);
  }
  dds_delete_qos(q);
  if (p->writer < 0) return endpoint_fail(n, err, errlen, topic, "writer of", p->writer);
  if (p->log_writer < 0)
    return endpoint_fail(n, err, errlen, topic, "log writer of", p->log_writer);
  return n->n_out++;
}

void cfs_node_add_rate(cfs_node *n, uint32_t rate_hz) {
  if (n->n_rates < (int)(sizeof n->rates / sizeof n->rates[0])) n->rates[n->n_rates++] = rate_hz;
}

void cfs_node_read_all(cfs_node *n) {
  n->read_all = 1;
}

static int publish_registration(cfs_node *n, char *err, size_t errlen) {
  cfsim_Registration r;
  memset(&r, 0, sizeof r);
  uint32_t vehicles[256];
  int nv = n->n_vehicles < 256 ? n->n_vehicles : 256;
  for (int v = 0; v < nv; v++)
    vehicles[v] = (uint32_t)v;
  char *reads[MAX_PORTS + 1];
  uint32_t read_rates[MAX_PORTS + 1];
  cfsim_PortDecl writes[MAX_PORTS];
  char *star = "*";
  int nr = 0;
  for (int i = 0; i < n->n_in; i++) {
    read_rates[nr] = n->in[i].read_rate_hz;
    reads[nr++] = n->in[i].topic;
  }
  if (n->read_all) {
    read_rates[nr] = 0;
    reads[nr++] = star;
  }
  for (int i = 0; i < n->n_out; i++) {
    writes[i].topic = n->out[i].topic;
    writes[i].type_name = (char *)n->out[i].type->name;
    writes[i].rate_hz = n->out[i].rate_hz;
    writes[i].offset_periods = n->out[i].offset_periods;
  }
  r.name = n->name;
  r.role = n->role;
  r.vehicles = (dds_sequence_uint32){(uint32_t)nv, (uint32_t)nv, vehicles, false};
  r.rates_hz = (dds_sequence_uint32){(uint32_t)n->n_rates, (uint32_t)n->n_rates, n->rates, false};
  r.reads = (dds_sequence_string){(uint32_t)nr, (uint32_t)nr, reads, false};
  r.writes = (dds_sequence_cfsim_PortDecl){(uint32_t)n->n_out, (uint32_t)n->n_out, writes, false};
  r.type_hash = n->cfg.type_hash;
  r.build_version = CFS_BUILD_VERSION;
  r.pid = (int32_t)getpid();
  r.derived_streams = true; /* log streams when recording, thinned streams when asked */
  r.read_rates_hz = (dds_sequence_uint32){(uint32_t)nr, (uint32_t)nr, read_rates, false};
  dds_return_t rc = cfs_write_now(n->w_reg, &r);
  return rc < 0 ? dds_fail(err, errlen, "publish registration", rc) : 0;
}

int cfs_node_join(cfs_node *n, cfs_start_info *start, char *err, size_t errlen) {
  if (publish_registration(n, err, errlen) != 0) return -1;
  dds_entity_t c = attach_read_cond(n, n->r_start, err, errlen);
  if (c < 0) return -1;
  double deadline = cfs_now_s() + n->cfg.run->start_timeout_s + 5.0;
  while (!n->started) {
    void *s[1] = {NULL};
    dds_sample_info_t info;
    if (dds_take(n->r_start, s, &info, 1, 1) > 0) {
      if (info.valid_data) {
        const cfsim_Start *st = s[0];
        cfs_start_info *si = &n->start;
        memset(si, 0, sizeof *si);
        snprintf(si->run_id, sizeof si->run_id, "%s", st->run_id);
        si->seed = st->seed;
        si->end_tick = st->end_tick;
        si->base_rate_hz = st->base_rate_hz;
        si->window_ticks = st->window_ticks;
        for (uint32_t i = 0; i < st->topics._length && i < CFS_MAX_TOPICS; i++) {
          const cfsim_TopicInfo *ti = &st->topics._buffer[i];
          cfs_topic_info *o = &si->topics[si->n_topics++];
          snprintf(o->topic, sizeof o->topic, "%s", ti->topic);
          snprintf(o->type_name, sizeof o->type_name, "%s", ti->type_name);
          snprintf(o->writer, sizeof o->writer, "%s", ti->writer);
          o->period_ticks = ti->period_ticks;
          o->writers = ti->writers;
          o->readers = ti->readers;
          o->log_stream = ti->log_stream;
          for (uint32_t j = 0; j < ti->thinned._length && j < CFS_MAX_THINNED; j++) {
            o->thinned[o->n_thinned] = ti->thinned._buffer[j];
            o->thinned_readers[o->n_thinned++] =
                j < ti->thinned_readers._length ? ti->thinned_readers._buffer[j] : 0;
          }
        }
        n->started = 1;
        if (st->config_digest != n->cfg.config_digest) {
          dds_return_loan(n->r_start, s, 1);
          snprintf(err, errlen,
                   "scenario differs from the time-master's (digest %016llx, "
                   "master %016llx): start every participant with the same scenario and --set",
                   (unsigned long long)n->cfg.config_digest, (unsigned long long)st->config_digest);
          return -1;
        }
        /* the master planned with this participant's registration (cfs_plan), so its base
         * clock fits every rate registered; a Start planned without it (a second participant
         * of the same name, refused) may not, and the core takes the base clock as given */
        for (int k = 0; k < n->n_rates; k++)
          if (n->rates[k] && si->base_rate_hz % n->rates[k] != 0) {
            dds_return_loan(n->r_start, s, 1);
            snprintf(err, errlen,
                     "the Start's base clock %u Hz is not a multiple of this participant's task "
                     "rate %u Hz: the time-master planned the run without its registration",
                     si->base_rate_hz, n->rates[k]);
            return -1;
          }
      }
      dds_return_loan(n->r_start, s, 1);
      continue;
    }
    cfs_node_drain_control(n);
    if (n->aborted) {
      snprintf(err, errlen, "%s", n->reason);
      return -1;
    }
    if (cfs_now_s() > deadline) {
      snprintf(err, errlen, "no Start from the time-master within %.1f s",
               n->cfg.run->start_timeout_s + 5.0);
      return -1;
    }
    if (pump(n, DDS_MSECS(100)) < 0) {
      snprintf(err, errlen, "waitset failed");
      return -1;
    }
  }
  dds_waitset_detach(n->ws, c);
  dds_delete(c);
  *start = n->start;
  return 0;
}

static const cfs_topic_info *find_topic(const cfs_node *n, const char *topic) {
  for (int i = 0; i < n->start.n_topics; i++)
    if (strcmp(n->start.topics[i].topic, topic) == 0) return &n->start.topics[i];
  return NULL;
}

/* Matched readers of a topic's writers (live and log stream) that belong to a named participant
 * (user data set, each name once): the run's participants, not an observer that happens to be
 * there. */
static uint32_t named_readers(const dds_entity_t *writers, int n_writers) {
  dds_instance_handle_t hs[64];
  dds_entity_t from[64];
  int n = 0;
  for (int w = 0; w < n_writers && n < 64; w++) {
    if (writers[w] <= 0) continue;
    dds_return_t m = dds_get_matched_subscriptions(writers[w], hs + n, (size_t)(64 - n));
    for (int i = 0; i < m && n < 64; i++)
      from[n++] = writers[w];
  }
  char names[64][64];
  uint32_t count = 0;
  for (int i = 0; i < n; i++) {
    dds_builtintopic_endpoint_t *ep = dds_get_matched_subscription_data(from[i], hs[i]);
    if (!ep) continue;
    void *ud = NULL;
    size_t sz = 0;
    if (dds_qget_userdata(ep->qos, &ud, &sz) && sz > 0 && sz < sizeof names[0]) {
      int seen = 0;
      for (uint32_t k = 0; k < count && !seen; k++)
        seen = strlen(names[k]) == sz && memcmp(names[k], ud, sz) == 0;
      if (!seen) {
        memcpy(names[count], ud, sz);
        names[count++][sz] = '\0';
      }
    }
    dds_free(ud);
    dds_builtintopic_free_endpoint(ep);
  }
  return count;
}

int cfs_node_ready(cfs_node *n, char *err, size_t errlen) {
  for (int i = 0; i < n->n_in; i++) {
    const cfs_topic_info *ti = find_topic(n, n->in[i].topic);
    if (!ti) {
      snprintf(err, errlen, "input topic '%s' has no writer in this run", n->in[i].topic);
      return -1;
    }
    if (create_port_reader(n, &n->in[i], ti, err, errlen) != 0) return -1;
    n->in[i].expect_writers = ti->writers;
  }
  for (int i = 0; i < n->n_out; i++) {
    const cfs_topic_info *ti = find_topic(n, n->out[i].topic);
    out_port *o = &n->out[i];
    o->expect_readers = ti ? ti->readers : 0;
    if (ti && create_thin_writers(n, o, ti, err, errlen) != 0) return -1;
    for (int j = 0; j < o->n_thin; j++)
      o->expect_readers -=
          o->thin_readers[j] < o->expect_readers ? o->thin_readers[j] : o->expect_readers;
  }
  double deadline = cfs_now_s() + n->cfg.run->start_timeout_s;
  for (;;) {
    const char *missing = NULL;
    uint32_t have = 0, want = 0;
    for (int i = 0; i < n->n_in && !missing; i++) {
      dds_subscription_matched_status_t st;
      if (dds_get_subscription_matched_status(n->in[i].reader, &st) == 0 &&
          st.current_count < n->in[i].expect_writers) {
        missing = n->in[i].topic;
        have = st.current_count;
        want = n->in[i].expect_writers;
      }
    }
    for (int i = 0; i < n->n_out && !missing; i++) {
      const out_port *o = &n->out[i];
      dds_entity_t live[2] = {o->writer, o->log_writer};
      uint32_t named = named_readers(live, 2);
      if (named < o->expect_readers) {
        missing = o->topic;
        have = named;
        want = o->expect_readers;
      }
      for (int j = 0; j < o->n_thin && !missing; j++)
        if ((named = named_readers(&o->thin_writer[j], 1)) < o->thin_readers[j]) {
          missing = o->topic;
          have = named;
          want = o->thin_readers[j];
        }
    }
    if (!missing) break;
    /* a QoS mismatch is otherwise silent: name the policy */
    for (int i = 0; i < n->n_in; i++) {
      dds_requested_incompatible_qos_status_t q;
      if (dds_get_requested_incompatible_qos_status(n->in[i].reader, &q) == 0 && q.total_count) {
        snprintf(err, errlen, "topic '%s': a writer offers incompatible QoS (policy id %d)",
                 n->in[i].topic, (int)q.last_policy_id);
        return -1;
      }
    }
    for (int i = 0; i < n->n_out; i++) {
      dds_offered_incompatible_qos_status_t q;
      if (dds_get_offered_incompatible_qos_status(n->out[i].writer, &q) == 0 && q.total_count) {
        snprintf(err, errlen, "topic '%s': a reader requests incompatible QoS (policy id %d)",
                 n->out[i].topic, (int)q.last_policy_id);
        return -1;
      }
    }
    if (cfs_now_s() > deadline) {
      snprintf(err, errlen,
               "topic '%s': %u of %u endpoints matched after %.1f s (a type "
               "mismatch, or a participant that is gone)",
               missing, have, want, n->cfg.run->start_timeout_s);
      return -1;
    }
    if (pump(n, DDS_MSECS(5)) < 0) return -1;
    if (n->aborted) {
      snprintf(err, errlen, "%s", n->reason);
      return -1;
    }
  }
  /* everything matched: from now on samples are judged, and the owners' are known */
  for (int i = 0; i < n->n_in; i++) {
    snprintf(n->in[i].writer, sizeof n->in[i].writer, "%s", find_topic(n, n->in[i].topic)->writer);
    if (learn_owner(&n->in[i], err, errlen) != 0) return -1;
  }
  /* report often enough that the master can slide the window without waiting for us */
  n->report_every = n->start.window_ticks / 2;
  if (n->report_every < 1) n->report_every = 1;
  return cfs_node_progress(n, -1, err, errlen);
}

int64_t cfs_node_input_period(const cfs_node *n, int reader) {
  return n->in[reader].period;
}

/* Send what the log streams hold: everything written so far reaches the recorder before the
 * progress that lets the time-master wait for it. */
static void flush_log_streams(cfs_node *n) {
  for (int i = 0; i < n->n_out; i++)
    if (n->out[i].log_writer > 0) dds_write_flush(n->out[i].log_writer);
}

static int publish_progress(cfs_node *n, int64_t tick, char *err, size_t errlen) {
  flush_log_streams(n);
  cfsim_Progress p = {.name = n->name, .tick = tick, .episode = n->episode, .phase = 0};
  dds_return_t rc = cfs_write_now(n->w_prog, &p);
  if (rc < 0) return dds_fail(err, errlen, "publish progress", rc);
  n->reported = tick;
  n->reported_wall = cfs_now_s();
  return 0;
}

int cfs_node_progress(cfs_node *n, int64_t tick, char *err, size_t errlen) {
  if (tick < 0) return publish_progress(n, tick, err, errlen);
  if (tick - n->reported >= n->report_every) return publish_progress(n, tick, err, errlen);
  return 0;
}

static int check_run(cfs_node *n, char *err, size_t errlen) {
  if (n->aborted || n->bad_input) {
    snprintf(err, errlen, "%s", n->reason);
    return -1;
  }
  return 0;
}

/* A reset is due once its end tick is behind the step to take. */
static int reset_due(const cfs_node *n, int64_t tick) {
  return n->reset_phase > 0 && tick > n->reset.end_tick;
}

int cfs_node_await_grant(cfs_node *n, int64_t tick, char *err, size_t errlen) {
  if (tick <= n->horizon && !reset_due(n, tick)) return 0;
  cfs_node_drain_control(n);
  double deadline = cfs_now_s() + n->wait_timeout_s;
  while (tick > n->horizon || reset_due(n, tick)) {
    if (check_run(n, err, errlen) != 0) return -1;
    if (n->stopped) return 1;
    if (reset_due(n, tick)) return CFS_NODE_RESET;
    /* all steps before tick are done: say so, then wait */
    if (n->reported < tick - 1 && publish_progress(n, tick - 1, err, errlen) != 0) return -1;
    if (cfs_now_s() > deadline) {
      snprintf(err, errlen, "no grant for tick %lld from the time-master within %.1f s",
               (long long)tick, n->wait_timeout_s);
      return -1;
    }
    if (pump(n, DDS_MSECS(100)) < 0) {
      snprintf(err, errlen, "waitset failed");
      return -1;
    }
  }
  return check_run(n, err, errlen);
}

static int read_sample(cfs_node *n, int reader, uint32_t vehicle, int64_t stamp, void *out,
                       int wait, char *err, size_t errlen) {
  in_port *p = &n->in[reader];
  if ((int)vehicle >= n->n_vehicles) {
    snprintf(err, errlen, "topic '%s': vehicle %u not served", p->topic, vehicle);
    return -1;
  }
  ring *r = &p->rings[vehicle];
  double deadline = 0;
  for (;;) {
    int64_t next = 0;
    int got = ring_get(r, stamp, out, &next);
    if (got == 1) return 1;
    if (got < 0) {
      snprintf(err, errlen, "topic '%s' vehicle %u: no sample stamped %lld (next is %lld)",
               p->topic, vehicle, (long long)stamp, (long long)next);
      return -1;
    }
    if (check_run(n, err, errlen) != 0) return -1;
    /* the episode ended before this step: its inputs may never come */
    if (reset_due(n, n->stepping)) return CFS_NODE_RESET;
    if (n->stopped) {
      snprintf(err, errlen, "run stopped while waiting for '%s' vehicle %u tick %lld", p->topic,
               vehicle, (long long)stamp);
      return -1;
    }
    if (!wait) {
      if (drain_data(n, p) < 0) return -1;
      if (ring_get(r, stamp, out, &next) == 1) return 1;
      return 0;
    }
    if (deadline == 0) {
      deadline = cfs_now_s() + n->wait_timeout_s;
    } else if (cfs_now_s() > deadline - n->wait_timeout_s + CFS_BLOCKED_REPORT_S) {
      /* waiting long for an input: say exactly how far we are, and again now and then, so
       * the time-master blames the participant that is really stuck (the one that does not
       * report) and not the ones waiting for it */
      if (cfs_node_report_blocked(n, n->stepping - 1, err, errlen) != 0) return -1;
    }
    if (cfs_now_s() > deadline) {
      snprintf(err, errlen,
               "topic '%s' vehicle %u: sample stamped %lld did not arrive within "
               "%.1f s",
               p->topic, vehicle, (long long)stamp, n->wait_timeout_s);
      return -1;
    }
    if (pump(n, DDS_MSECS(100)) < 0) {
      snprintf(err, errlen, "waitset failed");
      return -1;
    }
  }
}

int cfs_node_read(cfs_node *n, int reader, uint32_t vehicle, int64_t stamp, void *out, char *err,
                  size_t errlen) {
  int rc = read_sample(n, reader, vehicle, stamp, out, 1, err, errlen);
  return rc == 1 ? 0 : rc == CFS_NODE_RESET ? CFS_NODE_RESET : -1;
}

int cfs_node_poll(cfs_node *n, int reader, uint32_t vehicle, int64_t stamp, void *out, char *err,
                  size_t errlen) {
  return read_sample(n, reader, vehicle, stamp, out, 0, err, errlen);
}

/* Every data writer has a zero max blocking time (cfs_qos_data): dds_write never waits for
 * acknowledgements, it returns DDS_RETCODE_TIMEOUT, without sending, when the writer's history
 * is full. may_block: then wait here for acknowledgements and try again (never on Cyclone's
 * receive thread, which is the one that processes them); else CFS_NODE_WOULD_BLOCK, and the
 * same sample is written to the remaining writers by the next call. */
#define WRITE_BLOCK_S 10.0 /* as long as a reliable writer would have blocked */
static int write_sample(cfs_node *n, int writer, const void *sample, int may_block, char *err,
                        size_t errlen) {
  out_port *o = &n->out[writer];
  if (!o->todo) {
    o->todo = 1u | (o->log_writer > 0 ? 2u : 0u);
    int64_t stamp = cfs_sample_tick(o->type, sample); /* markers (< 0) go everywhere */
    for (int j = 0; j < o->n_thin; j++)
      if (stamp < 0 || stamp % o->thin_modulus[j] == 0) o->todo |= 4u << j;
  }
  double deadline = 0;
  for (int bit = 0; o->todo; bit++) {
    if (!(o->todo & (1u << bit))) continue;
    dds_entity_t w = bit == 0 ? o->writer : bit == 1 ? o->log_writer : o->thin_writer[bit - 2];
    dds_return_t rc;
    while ((rc = dds_write(w, sample)) == DDS_RETCODE_TIMEOUT) {
      if (!may_block) return CFS_NODE_WOULD_BLOCK;
      if (deadline == 0) deadline = cfs_now_s() + WRITE_BLOCK_S;
      if (cfs_now_s() > deadline) break;
      /* until everything is acknowledged (a retransmitting writer may go on only then), at
       * most 50 ms a round: each retry of the write forces a heartbeat, and a storm of them
       * under heavy loss only provokes more retransmits */
      dds_wait_for_acks(w, DDS_MSECS(50));
    }
    if (rc < 0) {
      o->todo = 0;
      snprintf(err, errlen, "topic '%s': write failed: %s", o->topic, dds_strretcode(rc));
      return -1;
    }
    o->todo &= ~(1u << bit);
  }
  return 0;
}

int cfs_node_write(cfs_node *n, int writer, const void *sample, char *err, size_t errlen) {
  return write_sample(n, writer, sample, 1, err, errlen);
}

int cfs_node_try_write(cfs_node *n, int writer, const void *sample, char *err, size_t errlen) {
  return write_sample(n, writer, sample, 0, err, errlen);
}

int cfs_node_flush(cfs_node *n, int writer, char *err, size_t errlen) {
  (void)err, (void)errlen;
  const out_port *o = &n->out[writer];
  dds_write_flush(o->writer); /* void in Cyclone 0.10: nothing to check */
  for (int j = 0; j < o->n_thin; j++)
    dds_write_flush(o->thin_writer[j]);
  return 0;
}

const char *cfs_node_stop_reason(const cfs_node *n) {
  return n->reason;
}

int cfs_node_aborted(const cfs_node *n, char *why, size_t whylen) {
  if (n->aborted && why) snprintf(why, whylen, "%s", n->reason);
  return n->aborted;
}

static void on_data_available(dds_entity_t reader, void *arg) {
  (void)reader;
  cfs_node *n = arg;
  n->on_data(n->on_data_arg);
}

static void on_master_liveliness(dds_entity_t reader, const dds_liveliness_changed_status_t st,
                                 void *arg) {
  (void)reader, (void)st;
  cfs_node *n = arg;
  n->on_data(n->on_data_arg);
}

int cfs_node_set_data_listener(cfs_node *n, void (*fn)(void *arg), void *arg, char *err,
                               size_t errlen) {
  n->on_data = fn;
  n->on_data_arg = arg;
  n->listener = dds_create_listener(n);
  if (!n->listener) {
    snprintf(err, errlen, "cannot create a DDS listener");
    return -1;
  }
  dds_lset_data_available(n->listener, on_data_available);
  for (int i = 0; i < n->n_in; i++) {
    dds_return_t rc = dds_set_listener(n->in[i].reader, n->listener);
    if (rc < 0) return dds_fail(err, errlen, "set listener", rc);
  }
  /* control wakes the stepping thread too: grants and the master's liveliness (both on the
   * grant reader), resets, Stop, Abort */
  n->grant_listener = dds_create_listener(n);
  if (!n->grant_listener) {
    snprintf(err, errlen, "cannot create a DDS listener");
    return -1;
  }
  dds_lset_data_available(n->grant_listener, on_data_available);
  dds_lset_liveliness_changed(n->grant_listener, on_master_liveliness);
  dds_return_t rc = dds_set_listener(n->r_grant, n->grant_listener);
  if (rc >= 0) rc = dds_set_listener(n->r_reset, n->listener);
  if (rc >= 0) rc = dds_set_listener(n->r_stop, n->listener);
  if (rc >= 0) rc = dds_set_listener(n->r_abort, n->listener);
  if (rc < 0) return dds_fail(err, errlen, "set listener", rc);
  return 0;
}

int64_t cfs_node_horizon(const cfs_node *n) {
  return n->horizon;
}
int cfs_node_stopped(const cfs_node *n) {
  return n->stopped;
}

void cfs_node_stepping(cfs_node *n, int64_t tick) {
  n->stepping = tick;
}

int cfs_node_report_blocked(cfs_node *n, int64_t done_tick, char *err, size_t errlen) {
  if (n->reported >= done_tick && cfs_now_s() - n->reported_wall < CFS_WAITING_REPORT_S) return 0;
  return publish_progress(n, done_tick > n->reported ? done_tick : n->reported, err, errlen);
}

void cfs_node_detach_listener(cfs_node *n) {
  /* dds_set_listener waits for a running callback to return: none runs after this */
  if (!n->listener) return;
  for (int i = 0; i < n->n_in; i++)
    dds_set_listener(n->in[i].reader, NULL);
  dds_set_listener(n->r_grant, NULL);
  dds_set_listener(n->r_reset, NULL);
  dds_set_listener(n->r_stop, NULL);
  dds_set_listener(n->r_abort, NULL);
  dds_delete_listener(n->listener);
  if (n->grant_listener) dds_delete_listener(n->grant_listener);
  n->listener = n->grant_listener = NULL;
}

/* ---- episodes ----------------------------------------------------------------------------- */

const cfs_episode *cfs_node_reset_pending(const cfs_node *n) {
  return n->reset_phase > 0 ? &n->reset : NULL;
}

uint32_t cfs_node_episode(const cfs_node *n) {
  return n->episode;
}

uint64_t cfs_node_reset_digest(const cfs_node *n) {
  return n->reset_digest;
}

static int publish_phase(cfs_node *n, uint32_t episode, int32_t phase, char *err, size_t errlen) {
  cfsim_Progress p = {.name = n->name, .tick = -1, .episode = episode, .phase = phase};
  dds_return_t rc = cfs_write_now(n->w_prog, &p);
  return rc < 0 ? dds_fail(err, errlen, "publish reset progress", rc) : 0;
}

/* The end-of-episode marker on every data writer: vehicle 0, stamped -(new episode). */
static int write_markers(cfs_node *n, uint32_t episode, char *err, size_t errlen) {
  size_t max = 0;
  for (int i = 0; i < n->n_out; i++)
    if (n->out[i].type->size > max) max = n->out[i].type->size;
  if (!n->marker && max && !(n->marker = calloc(1, max))) {
    snprintf(err, errlen, "out of memory");
    return -1;
  }
  for (int i = 0; i < n->n_out; i++) {
    memset(n->marker, 0, max);
    cfs_sample_stamp(n->out[i].type, n->marker, 0, -(int64_t)episode);
    if (cfs_node_write(n, i, n->marker, err, errlen) != 0 || cfs_node_flush(n, i, err, errlen) != 0)
      return -1;
  }
  flush_log_streams(n);
  return 0;
}

static void drop_held_samples(cfs_node *n) {
  for (int i = 0; i < n->n_in; i++) {
    in_port *p = &n->in[i];
    void *samples[TAKE_BATCH];
    dds_sample_info_t infos[TAKE_BATCH];
    dds_return_t got;
    do {
      samples[0] = NULL;
      got = dds_take(p->reader, samples, infos, TAKE_BATCH, TAKE_BATCH);
      if (got > 0) dds_return_loan(p->reader, samples, got);
    } while (got == TAKE_BATCH);
    for (int v = 0; v < n->n_vehicles; v++)
      p->rings[v].head = p->rings[v].count = 0;
  }
}

/* One round of a reset wait: 1 when the run stopped, -1 with err on abort, on the deadline
 * (waiting for `what`) or a failed waitset, else 0 after taking what arrived. */
static int reset_wait_round(cfs_node *n, double deadline, const char *what, char *err,
                            size_t errlen) {
  if (check_run(n, err, errlen) != 0) return -1;
  if (n->stopped) return 1;
  if (cfs_now_s() > deadline) {
    snprintf(err, errlen, "no %s within %.1f s", what, n->wait_timeout_s);
    return -1;
  }
  if (pump(n, DDS_MSECS(100)) < 0) {
    snprintf(err, errlen, "waitset failed");
    return -1;
  }
  return 0;
}

int cfs_node_await_reset(cfs_node *n, char *err, size_t errlen) {
  double deadline = cfs_now_s() + n->wait_timeout_s;
  cfs_node_drain_control(n);
  while (n->reset_phase < 1) {
    int rc = reset_wait_round(n, deadline, "reset from the time-master", err, errlen);
    if (rc != 0) return rc;
  }
  return 0;
}

int cfs_node_reset_quiesce(cfs_node *n, char *err, size_t errlen) {
  if (n->reset_phase < 1) {
    snprintf(err, errlen, "reset: no reset announced");
    return -1;
  }
  uint32_t next = n->reset.episode;
  if (write_markers(n, next, err, errlen) != 0) return -1;
  /* every input's owner has written its last sample of the episode once its marker is here */
  double deadline = cfs_now_s() + n->wait_timeout_s;
  for (;;) {
    const char *missing = NULL;
    for (int i = 0; i < n->n_in && !missing; i++)
      if (n->in[i].end_marker != next) missing = n->in[i].topic;
    if (!missing) break;
    char what[128];
    snprintf(what, sizeof what, "end-of-episode marker on '%s' (reset to episode %u)", missing,
             next);
    int rc = reset_wait_round(n, deadline, what, err, errlen);
    if (rc != 0) return rc;
  }
  /* what is held now is all of the old episode: nobody writes the new one before its grant */
  drop_held_samples(n);
  if (!n->reset.finish) return 0;
  /* the run ends after this episode: say so and wait for the Stop */
  if (publish_phase(n, next, 1, err, errlen) != 0) return -1;
  int rc;
  while ((rc = reset_wait_round(n, deadline, "Stop from the time-master", err, errlen)) == 0)
    ;
  return rc;
}

int cfs_node_reset_done(cfs_node *n, char *err, size_t errlen) {
  uint32_t next = n->reset.episode;
  n->episode = next;
  n->horizon = -1;
  n->reported = -1; /* the phase-1 report says "ready" for the new episode */
  n->stepping = 0;
  n->reset_phase = 0;
  return publish_phase(n, next, 1, err, errlen);
}

int cfs_node_enable_episode_requests(cfs_node *n, char *err, size_t errlen) {
  if (n->w_request > 0) return 0;
  n->w_request = control_endpoint(n, "episode_request", &cfsim_EpisodeRequest_desc, 1, err, errlen);
  return n->w_request < 0 ? -1 : 0;
}

int cfs_node_request_episode(cfs_node *n, const cfs_episode *e, char *err, size_t errlen) {
  if (n->w_request <= 0) {
    snprintf(err, errlen, "episode requests not enabled for '%s'", n->name);
    return -1;
  }
  char *settings[CFS_EPISODE_MAX_SETTINGS];
  for (int i = 0; i < e->n_settings; i++)
    settings[i] = (char *)e->settings[i];
  cfsim_EpisodeRequest r = {
      .name = n->name,
      .episode = e->episode,
      .end_tick = e->end_tick,
      .finish = e->finish != 0,
      .seed = e->seed,
      .settings = {(uint32_t)e->n_settings, (uint32_t)e->n_settings, settings, false}};
  dds_return_t rc = cfs_write_now(n->w_request, &r);
  return rc < 0 ? dds_fail(err, errlen, "publish episode request", rc) : 0;
}
