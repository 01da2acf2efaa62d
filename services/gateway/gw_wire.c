/* gw_wire: encoding with cfs_cbor's encoders into the caller's buffer; decoding token by token
 * with cfs_cbor's decoder (the run log's), so a datagram is never loaded into an item tree: a
 * garbage count cannot make us allocate, and every element must fit in the bytes that are there. */
#include "gw_wire.h"

#include "cfs_cbor.h"

#include <cbor.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

static const char *const type_names[GW_MSG_N_TYPES] = {"hello",  "welcome", "step",  "input",
                                                       "answer", "nak",     "error", "bye"};

const char *gw_wire_type_name(gw_msg_type type) {
  return type >= 0 && type < GW_MSG_N_TYPES ? type_names[type] : "?";
}

static void say(char *why, size_t whylen, const char *fmt, ...) {
  if (!why || whylen == 0) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(why, whylen, fmt, ap);
  va_end(ap);
}

/* ---- the fields of a message ---------------------------------------------------------------
 * Each key has a bit; a message type requires a set of them (WIRE.md lists the same). */
enum {
  F_V,
  F_TYPE,
  F_SESSION,
  F_SEQ,
  F_TASK,
  F_TICK,
  F_INDEX,
  F_INITIAL,
  F_TIME_US,
  F_ROLE,
  F_DEVICE,
  F_REASON,
  F_VEHICLES,
  F_REALTIME,
  F_TASKS,
  F_PARAMS,
  F_PORTS,
  F_N_FIELDS
};
static const char *const field_keys[F_N_FIELDS] = {
    "v",    "type",   "session", "seq",      "task",     "tick",  "index",  "initial", "time_us",
    "role", "device", "reason",  "vehicles", "realtime", "tasks", "params", "ports"};

#define BIT(f) (1u << (f))
#define COMMON (BIT(F_V) | BIT(F_TYPE) | BIT(F_SESSION))
static const unsigned required[GW_MSG_N_TYPES] = {
    [GW_MSG_HELLO] =
        COMMON | BIT(F_ROLE) | BIT(F_VEHICLES) | BIT(F_REALTIME) | BIT(F_TASKS) | BIT(F_PARAMS),
    [GW_MSG_WELCOME] = COMMON | BIT(F_DEVICE),
    [GW_MSG_STEP] = COMMON | BIT(F_SEQ) | BIT(F_TASK) | BIT(F_TICK) | BIT(F_INDEX) | BIT(F_PORTS),
    [GW_MSG_INPUT] = COMMON | BIT(F_SEQ) | BIT(F_TASK) | BIT(F_TICK) | BIT(F_INDEX) | BIT(F_PORTS),
    [GW_MSG_ANSWER] = COMMON | BIT(F_SEQ) | BIT(F_TASK) | BIT(F_TICK) | BIT(F_PORTS),
    [GW_MSG_NAK] = COMMON | BIT(F_SEQ) | BIT(F_REASON),
    [GW_MSG_ERROR] = COMMON | BIT(F_REASON),
    [GW_MSG_BYE] = COMMON,
};
/* optional fields a type may carry */
static const unsigned optional[GW_MSG_N_TYPES] = {
    [GW_MSG_STEP] = BIT(F_INITIAL),
    [GW_MSG_ANSWER] = BIT(F_TIME_US),
    [GW_MSG_ERROR] = BIT(F_SEQ),
};

/* ---- encoder --------------------------------------------------------------------------------- */

static void put_key(cfs_cbor_enc *e, int field) {
  cfs_cbor_text(e, field_keys[field]);
}

static void put_ports(cfs_cbor_enc *e, const gw_wire_ports *p) {
  cfs_cbor_array(e, (size_t)p->n);
  for (int k = 0; k < p->n; k++) {
    if (!p->present[k]) {
      cfs_cbor_null(e);
      continue;
    }
    cfs_cbor_array(e, (size_t)p->n_vehicles);
    for (int v = 0; v < p->n_vehicles; v++) {
      cfs_cbor_array(e, (size_t)p->n_values[k]);
      const double *x = p->values[k] + (size_t)v * (size_t)p->n_values[k];
      for (int i = 0; i < p->n_values[k]; i++)
        cfs_cbor_double(e, x[i]);
    }
  }
}

static void put_type_list(cfs_cbor_enc *e, int n, const char (*types)[GW_WIRE_NAME_LEN]) {
  cfs_cbor_array(e, (size_t)n);
  for (int i = 0; i < n; i++)
    cfs_cbor_text(e, types[i]);
}

static int check_limits(const gw_wire_msg *m, unsigned fields, char *why, size_t whylen) {
  if ((fields & BIT(F_SEQ)) && m->seq == 0) {
    say(why, whylen, "seq 0 is not used (sequence numbers start at 1)");
    return -1;
  }
  if ((fields & BIT(F_TICK)) && (m->tick < 0 || m->index < 0)) {
    say(why, whylen, "negative tick or index");
    return -1;
  }
  if (fields & BIT(F_PORTS)) {
    const gw_wire_ports *p = &m->ports;
    if (p->n < 0 || p->n > GW_WIRE_MAX_PORTS || p->n_vehicles < 0 ||
        p->n_vehicles > GW_WIRE_MAX_VEHICLES) {
      say(why, whylen, "%d ports of %d vehicles: limits are %d and %d", p->n, p->n_vehicles,
          GW_WIRE_MAX_PORTS, GW_WIRE_MAX_VEHICLES);
      return -1;
    }
    for (int k = 0; k < p->n; k++)
      if (p->present[k] && (p->n_values[k] < 0 || p->n_values[k] > GW_WIRE_MAX_VALUES ||
                            (!p->values[k] && p->n_values[k] * p->n_vehicles > 0))) {
        say(why, whylen, "port %d: %d values per sample (limit %d) or no values", k, p->n_values[k],
            GW_WIRE_MAX_VALUES);
        return -1;
      }
  }
  if ((fields & BIT(F_TASKS)) && (m->n_tasks < 0 || m->n_tasks > GW_WIRE_MAX_TASKS)) {
    say(why, whylen, "%d tasks (limit %d)", m->n_tasks, GW_WIRE_MAX_TASKS);
    return -1;
  }
  for (int t = 0; (fields & BIT(F_TASKS)) && t < m->n_tasks; t++)
    if (m->tasks[t].n_in < 0 || m->tasks[t].n_in > GW_WIRE_MAX_PORTS || m->tasks[t].n_out < 0 ||
        m->tasks[t].n_out > GW_WIRE_MAX_PORTS) {
      say(why, whylen, "task %d: too many ports", t);
      return -1;
    }
  if ((fields & BIT(F_PARAMS)) && (m->n_params < 0 || m->n_params > GW_WIRE_MAX_PARAMS)) {
    say(why, whylen, "%d parameters (limit %d)", m->n_params, GW_WIRE_MAX_PARAMS);
    return -1;
  }
  if ((fields & BIT(F_VEHICLES)) && (m->vehicles < 1 || m->vehicles > GW_WIRE_MAX_VEHICLES)) {
    say(why, whylen, "%u vehicles (1..%d)", m->vehicles, GW_WIRE_MAX_VEHICLES);
    return -1;
  }
  if ((fields & BIT(F_REALTIME)) && !(m->realtime >= 0 && isfinite(m->realtime))) {
    say(why, whylen, "real-time factor %g: must be finite and >= 0", m->realtime);
    return -1;
  }
  return 0;
}

gw_wire_status gw_wire_encode(const gw_wire_msg *m, uint8_t *buf, size_t cap, size_t *len,
                              char *why, size_t whylen) {
  if (m->type < 0 || m->type >= GW_MSG_N_TYPES) {
    say(why, whylen, "unknown message type %d", (int)m->type);
    return GW_WIRE_MALFORMED;
  }
  unsigned fields = required[m->type];
  if (m->type == GW_MSG_STEP && m->initial) fields |= BIT(F_INITIAL);
  if (m->type == GW_MSG_ANSWER && m->time_us) fields |= BIT(F_TIME_US);
  if (m->type == GW_MSG_ERROR && m->seq) fields |= BIT(F_SEQ);
  if (check_limits(m, fields, why, whylen) != 0) return GW_WIRE_MALFORMED;
  size_t n_fields = 0;
  for (int f = 0; f < F_N_FIELDS; f++)
    n_fields += (fields >> f) & 1u;
  cfs_cbor_enc e = {buf, cap < GW_WIRE_MAX_DATAGRAM ? cap : GW_WIRE_MAX_DATAGRAM, 0, false};
  cfs_cbor_map(&e, n_fields);
  /* field order: v first (a reader of another version stops there), then as in field_keys */
  for (int f = 0; f < F_N_FIELDS; f++) {
    if (!((fields >> f) & 1u)) continue;
    put_key(&e, f);
    switch (f) {
    case F_V:
      cfs_cbor_uint(&e, GW_WIRE_VERSION);
      break;
    case F_TYPE:
      cfs_cbor_text(&e, type_names[m->type]);
      break;
    case F_SESSION:
      cfs_cbor_uint(&e, m->session);
      break;
    case F_SEQ:
      cfs_cbor_uint(&e, m->seq);
      break;
    case F_TASK:
      cfs_cbor_uint(&e, m->task);
      break;
    case F_TICK:
      cfs_cbor_uint(&e, (uint64_t)m->tick);
      break;
    case F_INDEX:
      cfs_cbor_uint(&e, (uint64_t)m->index);
      break;
    case F_INITIAL:
      cfs_cbor_bool(&e, m->initial != 0);
      break;
    case F_TIME_US:
      cfs_cbor_uint(&e, m->time_us);
      break;
    case F_ROLE:
      cfs_cbor_text(&e, m->role);
      break;
    case F_DEVICE:
    case F_REASON:
      cfs_cbor_text(&e, m->text);
      break;
    case F_VEHICLES:
      cfs_cbor_uint(&e, m->vehicles);
      break;
    case F_REALTIME:
      cfs_cbor_double(&e, m->realtime);
      break;
    case F_TASKS:
      cfs_cbor_array(&e, (size_t)m->n_tasks);
      for (int t = 0; t < m->n_tasks; t++) {
        const gw_wire_task *tk = &m->tasks[t];
        cfs_cbor_map(&e, 4);
        cfs_cbor_text(&e, "name");
        cfs_cbor_text(&e, tk->name);
        cfs_cbor_text(&e, "rate_hz");
        cfs_cbor_uint(&e, tk->rate_hz);
        cfs_cbor_text(&e, "in");
        put_type_list(&e, tk->n_in, tk->in);
        cfs_cbor_text(&e, "out");
        put_type_list(&e, tk->n_out, tk->out);
      }
      break;
    case F_PARAMS:
      cfs_cbor_map(&e, (size_t)m->n_params);
      for (int i = 0; i < m->n_params; i++) {
        cfs_cbor_text(&e, m->params[i].key);
        cfs_cbor_text(&e, m->params[i].value);
      }
      break;
    case F_PORTS:
      put_ports(&e, &m->ports);
      break;
    }
  }
  if (e.full) {
    say(why, whylen, "%s message does not fit in %zu bytes", type_names[m->type], e.cap);
    return GW_WIRE_MALFORMED;
  }
  *len = e.len;
  return GW_WIRE_OK;
}

/* ---- decoder: one cfs_cbor_token per cbor_stream_decode call
 * ----------------------------------------- */

#define MAX_DEPTH 8

typedef struct {
  const uint8_t *data;
  size_t len, pos;
  char *why;
  size_t whylen;
} reader;

static int next(reader *r, cfs_cbor_token *t) {
  size_t at = r->pos;
  if (at >= r->len) {
    say(r->why, r->whylen, "truncated: %zu bytes end inside the message", r->len);
    return -1;
  }
  cfs_cbor_status st = cfs_cbor_next(r->data, r->len, &r->pos, t);
  if (st == CFS_CBOR_TRUNCATED) {
    say(r->why, r->whylen, "truncated: %zu bytes end inside the item at byte %zu", r->len, at);
    return -1;
  }
  if (st != CFS_CBOR_OK) {
    say(r->why, r->whylen, "invalid CBOR at byte %zu", at);
    return -1;
  }
  if (t->kind == CFS_CBOR_INDEFINITE || t->kind == CFS_CBOR_BREAK) {
    r->pos = at;
    say(r->why, r->whylen, "indefinite-length item at byte %zu (the wire uses definite lengths)",
        at);
    return -1;
  }
  return 0;
}

/* Every element takes at least one byte (a map pair two): refuse a count the datagram cannot
 * hold before looping over it. */
static int fits(reader *r, uint64_t n, uint64_t bytes_each, const char *what) {
  if (n > (r->len - r->pos) / bytes_each) {
    say(r->why, r->whylen,
        "truncated or false count: %s claims %llu elements, only %zu bytes follow", what,
        (unsigned long long)n, r->len - r->pos);
    return -1;
  }
  return 0;
}

static int skip(reader *r, int depth) {
  size_t at = r->pos, bad = at;
  cfs_cbor_status st = cfs_cbor_skip(r->data, r->len, &r->pos, depth, MAX_DEPTH, &bad);
  cfs_cbor_token t;
  switch (st) {
  case CFS_CBOR_OK:
    return 0;
  case CFS_CBOR_TRUNCATED:
    if (bad >= r->len)
      say(r->why, r->whylen, "truncated: %zu bytes end inside the message", r->len);
    else
      say(r->why, r->whylen, "truncated: %zu bytes end inside the item at byte %zu", r->len, bad);
    break;
  case CFS_CBOR_MALFORMED:
    say(r->why, r->whylen, "invalid CBOR at byte %zu", bad);
    break;
  case CFS_CBOR_INDEFINITE_ITEM:
    say(r->why, r->whylen, "indefinite-length item at byte %zu (the wire uses definite lengths)",
        bad);
    break;
  case CFS_CBOR_TOO_DEEP:
    say(r->why, r->whylen, "nested deeper than %d levels", MAX_DEPTH);
    break;
  case CFS_CBOR_FALSE_COUNT: /* the head at bad decoded before: decode it again for its count */
    r->pos = bad;
    if (cfs_cbor_next(r->data, r->len, &r->pos, &t) != CFS_CBOR_OK) t.u = 0;
    say(r->why, r->whylen,
        "truncated or false count: an item claims %llu elements, only %zu bytes follow",
        (unsigned long long)t.u, r->len - r->pos);
    break;
  }
  r->pos = at;
  return -1;
}

static int expect(reader *r, cfs_cbor_token *t, cfs_cbor_kind kind, const char *what) {
  size_t at = r->pos;
  if (next(r, t) != 0) return -1;
  if (t->kind != kind) {
    say(r->why, r->whylen, "%s: expected %s, found %s at byte %zu", what, cfs_cbor_kind_name(kind),
        cfs_cbor_kind_name(t->kind), at);
    return -1;
  }
  return 0;
}

static int read_uint(reader *r, uint64_t max, uint64_t *out, const char *what) {
  cfs_cbor_token t;
  if (expect(r, &t, CFS_CBOR_UINT, what) != 0) return -1;
  if (t.u > max) {
    say(r->why, r->whylen, "%s = %llu: out of range (max %llu)", what, (unsigned long long)t.u,
        (unsigned long long)max);
    return -1;
  }
  *out = t.u;
  return 0;
}

/* Any CBOR number: float of any width or integer (other encoders may shorten floats). */
static int read_number(reader *r, double *out, const char *what) {
  size_t at = r->pos;
  cfs_cbor_token t;
  if (next(r, &t) != 0) return -1;
  if (t.kind == CFS_CBOR_FLOAT)
    *out = t.d;
  else if (t.kind == CFS_CBOR_UINT)
    *out = (double)t.u;
  else if (t.kind == CFS_CBOR_NEGINT)
    *out = -1.0 - (double)t.u;
  else {
    say(r->why, r->whylen, "%s: expected a number at byte %zu", what, at);
    return -1;
  }
  return 0;
}

static int read_text(reader *r, char *out, size_t cap, const char *what) {
  cfs_cbor_token t;
  if (expect(r, &t, CFS_CBOR_TEXT, what) != 0) return -1;
  if (t.len >= cap || memchr(t.str, '\0', t.len)) {
    say(r->why, r->whylen, "%s: text of %zu bytes (at most %zu, no NUL)", what, t.len, cap - 1);
    return -1;
  }
  memcpy(out, t.str, t.len);
  out[t.len] = '\0';
  return 0;
}

static int read_type_list(reader *r, int *n, char (*types)[GW_WIRE_NAME_LEN], const char *what) {
  cfs_cbor_token t;
  if (expect(r, &t, CFS_CBOR_ARRAY, what) != 0) return -1;
  if (t.u > GW_WIRE_MAX_PORTS) {
    say(r->why, r->whylen, "%s: %llu ports (limit %d)", what, (unsigned long long)t.u,
        GW_WIRE_MAX_PORTS);
    return -1;
  }
  *n = (int)t.u;
  for (int i = 0; i < *n; i++)
    if (read_text(r, types[i], GW_WIRE_NAME_LEN, what) != 0) return -1;
  return 0;
}

static int read_tasks(reader *r, gw_wire_msg *m) {
  cfs_cbor_token t;
  if (expect(r, &t, CFS_CBOR_ARRAY, "tasks") != 0) return -1;
  if (t.u > GW_WIRE_MAX_TASKS) {
    say(r->why, r->whylen, "tasks: %llu tasks (limit %d)", (unsigned long long)t.u,
        GW_WIRE_MAX_TASKS);
    return -1;
  }
  m->n_tasks = (int)t.u;
  for (int k = 0; k < m->n_tasks; k++) {
    gw_wire_task *task = &m->tasks[k];
    cfs_cbor_token mt;
    if (expect(r, &mt, CFS_CBOR_MAP, "task") != 0 || fits(r, mt.u, 2, "task") != 0) return -1;
    unsigned seen = 0;
    for (uint64_t i = 0; i < mt.u; i++) {
      char key[16];
      if (read_text(r, key, sizeof key, "task key") != 0) return -1;
      int rc, bit;
      uint64_t rate = 0;
      if (strcmp(key, "name") == 0) {
        bit = 0;
        rc = read_text(r, task->name, sizeof task->name, "task name");
      } else if (strcmp(key, "rate_hz") == 0) {
        bit = 1;
        rc = read_uint(r, UINT32_MAX, &rate, "task rate_hz");
        task->rate_hz = (uint32_t)rate;
      } else if (strcmp(key, "in") == 0) {
        bit = 2;
        rc = read_type_list(r, &task->n_in, task->in, "task in");
      } else if (strcmp(key, "out") == 0) {
        bit = 3;
        rc = read_type_list(r, &task->n_out, task->out, "task out");
      } else {
        bit = -1;
        rc = skip(r, 3);
      }
      if (rc != 0) return -1;
      if (bit >= 0 && (seen & (1u << bit))) {
        say(r->why, r->whylen, "task %d: key '%s' twice", k, key);
        return -1;
      }
      if (bit >= 0) seen |= 1u << bit;
    }
    if (seen != 0xfu) {
      say(r->why, r->whylen, "task %d: needs name, rate_hz, in and out", k);
      return -1;
    }
  }
  return 0;
}

static int read_params(reader *r, gw_wire_msg *m) {
  cfs_cbor_token t;
  if (expect(r, &t, CFS_CBOR_MAP, "params") != 0) return -1;
  if (t.u > GW_WIRE_MAX_PARAMS) {
    say(r->why, r->whylen, "params: %llu parameters (limit %d)", (unsigned long long)t.u,
        GW_WIRE_MAX_PARAMS);
    return -1;
  }
  m->n_params = (int)t.u;
  for (int i = 0; i < m->n_params; i++)
    if (read_text(r, m->params[i].key, GW_WIRE_KEY_LEN, "parameter key") != 0 ||
        read_text(r, m->params[i].value, GW_WIRE_VALUE_LEN, "parameter value") != 0)
      return -1;
  return 0;
}

static int read_ports(reader *r, gw_wire_ports *p, double *store, size_t store_cap) {
  cfs_cbor_token t;
  if (expect(r, &t, CFS_CBOR_ARRAY, "ports") != 0) return -1;
  if (t.u > GW_WIRE_MAX_PORTS) {
    say(r->why, r->whylen, "ports: %llu ports (limit %d)", (unsigned long long)t.u,
        GW_WIRE_MAX_PORTS);
    return -1;
  }
  p->n = (int)t.u;
  p->n_vehicles = -1; /* set by the first present port; every other must agree */
  size_t used = 0;
  for (int k = 0; k < p->n; k++) {
    cfs_cbor_token pt;
    if (next(r, &pt) != 0) return -1;
    if (pt.kind == CFS_CBOR_NULL) continue;
    if (pt.kind != CFS_CBOR_ARRAY) {
      say(r->why, r->whylen, "port %d: expected an array of samples or null", k);
      return -1;
    }
    if (pt.u > GW_WIRE_MAX_VEHICLES || (p->n_vehicles >= 0 && pt.u != (uint64_t)p->n_vehicles)) {
      say(r->why, r->whylen, "port %d: %llu samples (limit %d; every port has one per vehicle)", k,
          (unsigned long long)pt.u, GW_WIRE_MAX_VEHICLES);
      return -1;
    }
    p->n_vehicles = (int)pt.u;
    p->present[k] = 1;
    p->n_values[k] = -1;
    p->values[k] = store ? store + used : NULL;
    for (int v = 0; v < p->n_vehicles; v++) {
      cfs_cbor_token st;
      if (expect(r, &st, CFS_CBOR_ARRAY, "sample") != 0) return -1;
      if (st.u > GW_WIRE_MAX_VALUES || (p->n_values[k] >= 0 && st.u != (uint64_t)p->n_values[k])) {
        say(r->why, r->whylen, "port %d vehicle %d: %llu values (limit %d, same for every sample)",
            k, v, (unsigned long long)st.u, GW_WIRE_MAX_VALUES);
        return -1;
      }
      p->n_values[k] = (int)st.u;
      if (used + st.u > store_cap) {
        say(r->why, r->whylen, "ports hold more than %zu values", store_cap);
        return -1;
      }
      for (uint64_t i = 0; i < st.u; i++)
        if (read_number(r, &store[used++], "sample value") != 0) return -1;
    }
    if (p->n_values[k] < 0) p->n_values[k] = 0; /* a port of zero vehicles */
  }
  if (p->n_vehicles < 0) p->n_vehicles = 0;
  return 0;
}

static int find_field(const cfs_cbor_token *key) {
  for (int f = 0; f < F_N_FIELDS; f++)
    if (strlen(field_keys[f]) == key->len && memcmp(field_keys[f], key->str, key->len) == 0)
      return f;
  return -1;
}

static int read_field(reader *r, gw_wire_msg *m, int f, double *store, size_t store_cap) {
  uint64_t u = 0;
  int rc = 0;
  cfs_cbor_token t;
  switch (f) {
  case F_TYPE: {
    char name[16];
    if (read_text(r, name, sizeof name, "type") != 0) return -1;
    for (int k = 0; k < GW_MSG_N_TYPES; k++)
      if (strcmp(name, type_names[k]) == 0) {
        m->type = (gw_msg_type)k;
        return 0;
      }
    say(r->why, r->whylen, "unknown message type '%s'", name);
    return -1;
  }
  case F_SESSION:
    rc = read_uint(r, UINT64_MAX, &m->session, "session");
    break;
  case F_SEQ:
    rc = read_uint(r, UINT64_MAX, &m->seq, "seq");
    if (rc == 0 && m->seq == 0) {
      say(r->why, r->whylen, "seq 0 is not used (sequence numbers start at 1)");
      return -1;
    }
    break;
  case F_TASK:
    rc = read_uint(r, GW_WIRE_MAX_TASKS - 1, &u, "task");
    m->task = (uint32_t)u;
    break;
  case F_TICK:
    rc = read_uint(r, INT64_MAX, &u, "tick");
    m->tick = (int64_t)u;
    break;
  case F_INDEX:
    rc = read_uint(r, INT64_MAX, &u, "index");
    m->index = (int64_t)u;
    break;
  case F_INITIAL:
    rc = expect(r, &t, CFS_CBOR_BOOL, "initial");
    m->initial = rc == 0 && t.b;
    break;
  case F_TIME_US:
    rc = read_uint(r, UINT64_MAX, &m->time_us, "time_us");
    break;
  case F_ROLE:
    rc = read_text(r, m->role, sizeof m->role, "role");
    break;
  case F_DEVICE:
    rc = read_text(r, m->text, sizeof m->text, "device");
    break;
  case F_REASON:
    rc = read_text(r, m->text, sizeof m->text, "reason");
    break;
  case F_VEHICLES:
    rc = read_uint(r, GW_WIRE_MAX_VEHICLES, &u, "vehicles");
    m->vehicles = (uint32_t)u;
    if (rc == 0 && u == 0) {
      say(r->why, r->whylen, "vehicles = 0");
      return -1;
    }
    break;
  case F_REALTIME:
    rc = read_number(r, &m->realtime, "realtime");
    if (rc == 0 && !(m->realtime >= 0 && isfinite(m->realtime))) {
      say(r->why, r->whylen, "realtime = %g: must be finite and >= 0", m->realtime);
      return -1;
    }
    break;
  case F_TASKS:
    rc = read_tasks(r, m);
    break;
  case F_PARAMS:
    rc = read_params(r, m);
    break;
  case F_PORTS:
    rc = read_ports(r, &m->ports, store, store_cap);
    break;
  }
  return rc;
}

gw_wire_status gw_wire_decode(gw_wire_msg *m, const uint8_t *data, size_t len, double *store,
                              size_t store_cap, char *why, size_t whylen) {
  memset(m, 0, sizeof *m);
  m->type = GW_MSG_N_TYPES;
  reader r = {data, len, 0, why, whylen};
  cfs_cbor_token t;
  if (len == 0) {
    say(why, whylen, "empty datagram");
    return GW_WIRE_MALFORMED;
  }
  if (expect(&r, &t, CFS_CBOR_MAP, "message") != 0) return GW_WIRE_MALFORMED;
  uint64_t n_pairs = t.u;
  if (n_pairs == 0 || fits(&r, n_pairs, 2, "message") != 0) {
    if (n_pairs == 0) say(why, whylen, "empty map: no version field");
    return GW_WIRE_MALFORMED;
  }
  unsigned seen = 0;
  for (uint64_t i = 0; i < n_pairs; i++) {
    cfs_cbor_token key;
    if (expect(&r, &key, CFS_CBOR_TEXT, "message key") != 0) return GW_WIRE_MALFORMED;
    int f = find_field(&key);
    if (i == 0) {
      /* the version comes first, so a message of another version is named as such however
       * the rest of it is laid out */
      uint64_t v;
      if (f != F_V) {
        say(why, whylen, "the first key is '%.*s', not the version 'v'", (int)key.len, key.str);
        return GW_WIRE_MALFORMED;
      }
      if (read_uint(&r, UINT32_MAX, &v, "v") != 0) return GW_WIRE_MALFORMED;
      m->version = (uint32_t)v;
      if (v != GW_WIRE_VERSION) {
        /* best effort: the type, if it follows as in this version */
        cfs_cbor_token k2;
        reader peek = r;
        char ignore[8];
        peek.why = ignore;
        peek.whylen = sizeof ignore;
        if (n_pairs > 1 && next(&peek, &k2) == 0 && k2.kind == CFS_CBOR_TEXT &&
            find_field(&k2) == F_TYPE)
          (void)read_field(&peek, m, F_TYPE, store, store_cap);
        say(why, whylen, "wire version %llu, this end speaks version %d", (unsigned long long)v,
            GW_WIRE_VERSION);
        return GW_WIRE_VERSION_MISMATCH;
      }
      seen |= BIT(F_V);
      continue;
    }
    if (f < 0) { /* a key this version does not know: skip it */
      if (skip(&r, 1) != 0) return GW_WIRE_MALFORMED;
      continue;
    }
    if (seen & BIT(f)) {
      say(why, whylen, "key '%s' appears twice", field_keys[f]);
      return GW_WIRE_MALFORMED;
    }
    seen |= BIT(f);
    if (f == F_V || read_field(&r, m, f, store, store_cap) != 0) {
      if (f == F_V) say(why, whylen, "key 'v' appears twice");
      return GW_WIRE_MALFORMED;
    }
  }
  if (r.pos != len) {
    say(why, whylen, "%zu bytes after the message", len - r.pos);
    return GW_WIRE_MALFORMED;
  }
  if (!(seen & BIT(F_TYPE))) {
    say(why, whylen, "no message type");
    return GW_WIRE_MALFORMED;
  }
  unsigned need = required[m->type], allowed = need | optional[m->type];
  for (int f = 0; f < F_N_FIELDS; f++) {
    if ((need & BIT(f)) && !(seen & BIT(f))) {
      say(why, whylen, "%s message without '%s'", type_names[m->type], field_keys[f]);
      return GW_WIRE_MALFORMED;
    }
    if ((seen & BIT(f)) && !(allowed & BIT(f))) {
      say(why, whylen, "%s message with '%s', which it does not carry", type_names[m->type],
          field_keys[f]);
      return GW_WIRE_MALFORMED;
    }
  }
  return GW_WIRE_OK;
}

int gw_wire_ports_check(const gw_wire_ports *ports, int n, int n_vehicles, const int *n_values,
                        const int *present, char *why, size_t whylen) {
  if (ports->n != n) {
    say(why, whylen, "%d ports, expected %d", ports->n, n);
    return -1;
  }
  for (int k = 0; k < n; k++) {
    int want = present ? present[k] : 1;
    if (ports->present[k] != want) {
      say(why, whylen, "port %d is %s, expected %s", k, ports->present[k] ? "there" : "null",
          want ? "samples" : "null");
      return -1;
    }
    if (!want) continue;
    if (ports->n_vehicles != n_vehicles || ports->n_values[k] != n_values[k]) {
      say(why, whylen, "port %d: %d samples of %d values, expected %d of %d", k, ports->n_vehicles,
          ports->n_values[k], n_vehicles, n_values[k]);
      return -1;
    }
  }
  return 0;
}

gw_seq_class gw_wire_seq_classify(const gw_wire_seq *s, uint64_t seq) {
  if (seq == s->last + 1) return GW_SEQ_NEXT;
  if (seq > s->last) return GW_SEQ_GAP;
  if (seq == s->last) return GW_SEQ_DUPLICATE;
  return GW_SEQ_OLD;
}

uint64_t gw_wire_seq_accept(gw_wire_seq *s, uint64_t seq) {
  uint64_t skipped = seq > s->last ? seq - s->last - 1 : 0;
  if (seq > s->last) s->last = seq;
  return skipped;
}
