#include "crtp_session.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "cfs_time.h"

#define RESEND_S 0.1

static const struct {
  const char *group, *name;
  int block;
} vars[CRTP_N_VARS] = {
    {"stateEstimate", "x", 0},    {"stateEstimate", "y", 0},     {"stateEstimate", "z", 0},
    {"stateEstimate", "vx", 0},   {"stateEstimate", "vy", 0},    {"stateEstimate", "vz", 0},
    {"stateEstimate", "roll", 1}, {"stateEstimate", "pitch", 1}, {"stateEstimate", "yaw", 1},
    {"controller", "r_roll", 1},  {"controller", "r_pitch", 1},  {"controller", "r_yaw", 1},
    {"stateEstimate", "qx", 2},   {"stateEstimate", "qy", 2},    {"stateEstimate", "qz", 2},
    {"stateEstimate", "qw", 2},
};

const char *crtp_var_group(int i) {
  return vars[i].group;
}
const char *crtp_var_name(int i) {
  return vars[i].name;
}
int crtp_var_block(int i) {
  return vars[i].block;
}

int crtp_session_take(crtp_session *s, const crtp_packet *p) {
  crtp_log_data d;
  if (p->port != CRTP_PORT_LOG || p->channel != CRTP_CH_LOG_DATA) {
    s->other_packets++;
    return 0;
  }
  if (crtp_log_data_parse(p, &d) != 0 || d.block >= CRTP_N_BLOCKS) {
    s->bad_data++;
    return -1;
  }
  uint8_t types[CRTP_N_VARS];
  int idx[CRTP_N_VARS], n = 0;
  for (int i = 0; i < CRTP_N_VARS; i++)
    if (vars[i].block == d.block) {
      types[n] = s->var_type[i];
      idx[n++] = i;
    }
  double v[CRTP_N_VARS];
  if (crtp_log_block_decode(&d, types, n, v) != 0) {
    s->bad_data++;
    return -1;
  }
  for (int k = 0; k < n; k++)
    s->pose.v[idx[k]] = v[k];
  s->pose.blocks_seen |= 1u << d.block;
  s->pose.timestamp_ms[d.block] = d.timestamp_ms;
  s->pose.packets++;
  return 1;
}

typedef int (*reply_match)(const crtp_packet *req, const crtp_packet *reply);

/* Sends req until a packet that match() accepts comes, within s->timeout_s. */
static int request(crtp_session *s, const crtp_packet *req, reply_match match, crtp_packet *reply,
                   const char *what, char *err, size_t errlen) {
  double t = cfs_now_s(), deadline = t + s->timeout_s, resend_at = t;
  int refused = 0;
  while ((t = cfs_now_s()) < deadline) {
    if (t >= resend_at) {
      if (s->link->send(s->link, req) != 0 && errno != ECONNREFUSED) {
        snprintf(err, errlen, "%s: sending %s: %s", s->link->uri, what, strerror(errno));
        return -1;
      }
      if (resend_at > 0 && t > resend_at) s->resent++;
      resend_at = t + RESEND_S;
    }
    double wait = (resend_at < deadline ? resend_at : deadline) - cfs_now_s();
    int got = s->link->recv(s->link, reply, wait > 0 ? wait : 0);
    if (got == CRTP_LINK_REFUSED) {
      refused = 1;
      continue;
    }
    if (got < 0) {
      snprintf(err, errlen, "%s: receiving: %s", s->link->uri, strerror(errno));
      return -1;
    }
    if (got == 1) {
      if (match(req, reply)) return 0;
      crtp_session_take(s, reply); /* log data, or an answer to an earlier request */
    }
  }
  snprintf(err, errlen, "the Crazyflie at %s did not answer %s within %.1f s%s", s->link->uri, what,
           s->timeout_s,
           refused ? " (its port is closed: connection refused; is it running?)" : "");
  return -1;
}

static int same_cmd(const crtp_packet *q, const crtp_packet *r) {
  return r->port == q->port && r->channel == q->channel && r->len >= 1 && q->len >= 1 &&
         r->data[0] == q->data[0];
}
/* TOC item: the same command and id */
static int same_item(const crtp_packet *q, const crtp_packet *r) {
  return same_cmd(q, r) && r->len >= 3 && q->len >= 3 && r->data[1] == q->data[1] &&
         r->data[2] == q->data[2];
}
/* log control: the same command and block */
static int same_block(const crtp_packet *q, const crtp_packet *r) {
  return same_cmd(q, r) && r->len >= 3 &&
         (q->data[0] == CRTP_LOG_RESET || r->data[1] == q->data[1]);
}
/* param read: the same id */
static int same_param(const crtp_packet *q, const crtp_packet *r) {
  return r->port == q->port && r->channel == q->channel && r->len >= 3 &&
         r->data[0] == q->data[0] && r->data[1] == q->data[1];
}

static int ends_with(const char *s, const char *suffix) {
  size_t n = strlen(s), k = strlen(suffix);
  return n >= k && strcmp(s + n - k, suffix) == 0;
}
static int is_gain(const char *name) {
  return ends_with(name, "_kp") || ends_with(name, "_ki") || ends_with(name, "_kd") ||
         ends_with(name, "_kff");
}

static int read_tocs(crtp_session *s, char *err, size_t errlen) {
  crtp_packet q, r;
  crtp_toc_info_request(&q, CRTP_PORT_LOG);
  if (request(s, &q, same_cmd, &r, "the log TOC info request (port 5)", err, errlen) != 0)
    return -1;
  if (crtp_toc_info_parse(&r, 1, &s->log_toc) != 0) {
    snprintf(err, errlen, "%s: malformed log TOC info reply (%u bytes)", s->link->uri, r.len);
    return -1;
  }
  int found[CRTP_N_VARS] = {0};
  for (unsigned id = 0; id < s->log_toc.count; id++) {
    char what[64];
    crtp_toc_item item;
    snprintf(what, sizeof what, "log TOC item %u", id);
    crtp_toc_item_request(&q, CRTP_PORT_LOG, (uint16_t)id);
    if (request(s, &q, same_item, &r, what, err, errlen) != 0) return -1;
    if (crtp_toc_item_parse(&r, &item) != 0) {
      snprintf(err, errlen, "%s: malformed reply to %s", s->link->uri, what);
      return -1;
    }
    for (int i = 0; i < CRTP_N_VARS; i++)
      if (strcmp(item.group, vars[i].group) == 0 && strcmp(item.name, vars[i].name) == 0) {
        if (crtp_log_type_size(item.type) == 0) {
          snprintf(err, errlen, "%s: log variable %s.%s has unknown type %u", s->link->uri,
                   item.group, item.name, item.type);
          return -1;
        }
        s->var_id[i] = item.id;
        s->var_type[i] = item.type;
        found[i] = 1;
      }
  }
  for (int i = 0; i < CRTP_N_VARS; i++)
    if (!found[i]) {
      snprintf(err, errlen, "%s: the log TOC (%u variables) has no %s.%s", s->link->uri,
               s->log_toc.count, vars[i].group, vars[i].name);
      return -1;
    }
  crtp_toc_info_request(&q, CRTP_PORT_PARAM);
  if (request(s, &q, same_cmd, &r, "the param TOC info request (port 2)", err, errlen) != 0)
    return -1;
  if (crtp_toc_info_parse(&r, 0, &s->param_toc) != 0) {
    snprintf(err, errlen, "%s: malformed param TOC info reply", s->link->uri);
    return -1;
  }
  for (unsigned id = 0; id < s->param_toc.count; id++) {
    char what[64];
    crtp_toc_item item;
    snprintf(what, sizeof what, "param TOC item %u", id);
    crtp_toc_item_request(&q, CRTP_PORT_PARAM, (uint16_t)id);
    if (request(s, &q, same_item, &r, what, err, errlen) != 0) return -1;
    if (crtp_toc_item_parse(&r, &item) != 0) {
      snprintf(err, errlen, "%s: malformed reply to %s", s->link->uri, what);
      return -1;
    }
    crtp_param_ref *const written[] = {&s->estimator, &s->kalman_reset};
    for (size_t i = 0; i < sizeof written / sizeof written[0]; i++) {
      crtp_param_ref *w = written[i];
      if (strcmp(item.group, w->group) != 0 || strcmp(item.name, w->name) != 0) continue;
      w->found = 1;
      w->id = item.id;
      w->type = item.type;
    }
    if (!is_gain(item.name) || s->n_gains == CRTP_MAX_GAINS) continue;
    crtp_param_value pv;
    snprintf(what, sizeof what, "the read of param %s.%s", item.group, item.name);
    crtp_param_read_request(&q, item.id);
    if (request(s, &q, same_param, &r, what, err, errlen) != 0) return -1;
    double v;
    if (crtp_param_read_parse(&r, &pv) != 0 || pv.status != 0 ||
        crtp_param_value_decode(item.type, pv.value, pv.value_len, &v) < 0) {
      snprintf(err, errlen, "%s: %s failed (status %u, %zu value bytes, type 0x%02x)", s->link->uri,
               what, pv.status, pv.value_len, item.type);
      return -1;
    }
    snprintf(s->gain_name[s->n_gains], sizeof s->gain_name[0], "%s.%s", item.group, item.name);
    s->gain[s->n_gains++] = v;
  }
  return 0;
}

static int start_blocks(crtp_session *s, unsigned period_ms, char *err, size_t errlen) {
  crtp_packet q, r;
  crtp_log_reply lr;
  crtp_log_reset_request(&q);
  if (request(s, &q, same_block, &r, "the log reset", err, errlen) != 0) return -1;
  for (int b = 0; b < CRTP_N_BLOCKS; b++) {
    crtp_log_entry e[CRTP_LOG_MAX_ENTRIES];
    int n = 0;
    size_t bytes = 0;
    for (int i = 0; i < CRTP_N_VARS; i++)
      if (vars[i].block == b) {
        e[n++] = (crtp_log_entry){s->var_type[i], s->var_id[i]};
        bytes += crtp_log_type_size(s->var_type[i]);
      }
    if (bytes > CRTP_MAX_PAYLOAD - 4) {
      snprintf(err, errlen, "%s: log block %d needs %zu bytes of data (at most 26)", s->link->uri,
               b, bytes);
      return -1;
    }
    char what[64];
    snprintf(what, sizeof what, "the creation of log block %d", b);
    if (crtp_log_create_request(&q, (uint8_t)b, e, n) != 0 ||
        request(s, &q, same_block, &r, what, err, errlen) != 0)
      return -1;
    if (crtp_log_reply_parse(&r, &lr) != 0 || lr.result != 0) {
      snprintf(err, errlen, "%s: the Crazyflie refused %s (errno %u)", s->link->uri, what,
               lr.result);
      return -1;
    }
    snprintf(what, sizeof what, "the start of log block %d", b);
    crtp_log_start_request(&q, (uint8_t)b, period_ms);
    if (request(s, &q, same_block, &r, what, err, errlen) != 0) return -1;
    if (crtp_log_reply_parse(&r, &lr) != 0 || lr.result != 0) {
      snprintf(err, errlen, "%s: the Crazyflie refused %s (errno %u)", s->link->uri, what,
               lr.result);
      return -1;
    }
  }
  /* every block delivers before the object may fly */
  double deadline = cfs_now_s() + s->timeout_s;
  unsigned all = (1u << CRTP_N_BLOCKS) - 1;
  while ((s->pose.blocks_seen & all) != all) {
    double wait = deadline - cfs_now_s();
    if (wait <= 0) {
      snprintf(err, errlen, "%s: log blocks started but %s within %.1f s (blocks seen 0x%x)",
               s->link->uri, s->pose.blocks_seen ? "not all delivered data" : "no log data came",
               s->timeout_s, s->pose.blocks_seen);
      return -1;
    }
    int got = s->link->recv(s->link, &r, wait);
    if (got < 0 && got != CRTP_LINK_REFUSED) {
      snprintf(err, errlen, "%s: receiving: %s", s->link->uri, strerror(errno));
      return -1;
    }
    if (got == 1) crtp_session_take(s, &r);
  }
  return 0;
}

int crtp_session_connect(crtp_session *s, crtp_link *link, double timeout_s, unsigned period_ms,
                         char *err, size_t errlen) {
  memset(s, 0, sizeof *s);
  s->link = link;
  s->timeout_s = timeout_s;
  s->estimator = (crtp_param_ref){.group = "stabilizer", .name = "estimator"};
  s->kalman_reset = (crtp_param_ref){.group = "kalman", .name = "resetEstimation"};
  if (read_tocs(s, err, errlen) != 0) return -1;
  return start_blocks(s, period_ms, err, errlen);
}

/* param write: the request back (the same id and value) */
static int same_write(const crtp_packet *q, const crtp_packet *r) {
  return r->port == q->port && r->channel == q->channel && r->len == q->len &&
         memcmp(r->data, q->data, q->len) == 0;
}

/* p = value, an integer param found in the TOC, and the Crazyflie's answer (the request back). */
static int write_int_param(crtp_session *s, const crtp_param_ref *p, int value, const char *why,
                           char *err, size_t errlen) {
  crtp_packet q, r;
  if (!p->found) {
    snprintf(err, errlen, "%s: the param TOC has no %s.%s", s->link->uri, p->group, p->name);
    return -1;
  }
  if (crtp_param_write_encode(&q, p->id, p->type, value) != 0) {
    snprintf(err, errlen, "%s: %s.%s has type 0x%02x, not an integer", s->link->uri, p->group,
             p->name, p->type);
    return -1;
  }
  char what[96];
  snprintf(what, sizeof what, "the write of %s.%s = %d%s", p->group, p->name, value, why);
  return request(s, &q, same_write, &r, what, err, errlen);
}

int crtp_session_select_kalman(crtp_session *s, char *err, size_t errlen) {
  enum { KALMAN = 2 };
  if (write_int_param(s, &s->estimator, KALMAN, " (Kalman)", err, errlen) != 0) return -1;
  return write_int_param(s, &s->kalman_reset, 1, "", err, errlen);
}
