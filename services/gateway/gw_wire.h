/* gw_wire: the gateway <-> device wire format (WIRE.md beside this file), CBOR over UDP.
 *
 * One datagram carries one message: a CBOR map with text keys. This module only turns messages
 * into bytes and back and keeps sequence numbers in order; it has no sockets, no DDS and no
 * allocation. A datagram that is not a well-formed message of this version is rejected with a
 * reason, whatever its bytes. */
#ifndef GW_WIRE_H
#define GW_WIRE_H

#include <stddef.h>
#include <stdint.h>

#define GW_WIRE_VERSION 1
#define GW_WIRE_MAX_DATAGRAM 65507 /* the largest UDP payload over IPv4 */
#define GW_WIRE_MAX_PORTS 8
#define GW_WIRE_MAX_TASKS 4
#define GW_WIRE_MAX_VEHICLES 256
#define GW_WIRE_MAX_VALUES 32 /* float64 values in one sample */
#define GW_WIRE_MAX_PARAMS 512
#define GW_WIRE_NAME_LEN 32
#define GW_WIRE_KEY_LEN 96
#define GW_WIRE_VALUE_LEN 160
#define GW_WIRE_TEXT_LEN 256

typedef enum {
  GW_MSG_HELLO,   /* gateway -> device: open a session (role, tasks, parameters, mode) */
  GW_MSG_WELCOME, /* device -> gateway: session accepted */
  GW_MSG_STEP,    /* gateway -> device, lockstep: run one step (or `initial`), answer it */
  GW_MSG_INPUT,   /* gateway -> device, real time: latest inputs of a task, no answer */
  GW_MSG_ANSWER,  /* device -> gateway: a step's outputs */
  GW_MSG_NAK,     /* device -> gateway: a datagram was unreadable; please resend `seq` */
  GW_MSG_ERROR,   /* either way: the session cannot go on, `reason` says why */
  GW_MSG_BYE,     /* gateway -> device: the run is over */
  GW_MSG_N_TYPES
} gw_msg_type;

/* The samples of a message: n ports, each null (absent) or n_vehicles samples of n_values[p]
 * float64 each, vehicle-major (vehicle v's values start at v * n_values[p]). */
typedef struct {
  int n;
  int n_vehicles;
  int present[GW_WIRE_MAX_PORTS];
  int n_values[GW_WIRE_MAX_PORTS];
  const double *values[GW_WIRE_MAX_PORTS];
} gw_wire_ports;

/* A task as the hello describes it: name, rate and the IDL types of its ports. */
typedef struct {
  char name[GW_WIRE_NAME_LEN];
  uint32_t rate_hz;
  int n_in, n_out;
  char in[GW_WIRE_MAX_PORTS][GW_WIRE_NAME_LEN];
  char out[GW_WIRE_MAX_PORTS][GW_WIRE_NAME_LEN];
} gw_wire_task;

typedef struct {
  char key[GW_WIRE_KEY_LEN];
  char value[GW_WIRE_VALUE_LEN];
} gw_wire_param;

/* One message. Which fields a type carries is in WIRE.md (and gw_wire_encode); the others are
 * ignored when encoding and zero after decoding. */
typedef struct {
  uint32_t version; /* GW_WIRE_VERSION when encoding; what the datagram said when decoding */
  gw_msg_type type;
  uint64_t session; /* chosen by the gateway in its hello, repeated by every message */
  uint64_t seq;     /* >= 1: request number (gateway), or answer number (real-time device) */
  uint32_t task;    /* index into the hello's task list */
  int64_t tick;     /* base tick (>= 0) of the step, or of the inputs an answer was made from */
  int64_t index;    /* step number of the task: tick / period */
  int initial;      /* step: run the task's `initial` (tick-0 outputs that lead a period) */
  uint64_t time_us; /* answer, real time: device clock at sending, us since its first input */
  char role[GW_WIRE_NAME_LEN]; /* hello */
  char text[GW_WIRE_TEXT_LEN]; /* welcome: the device's self-description; nak, error: reason */
  uint32_t vehicles;           /* hello */
  double realtime;             /* hello: 0 lockstep; F > 0 real time at F x wall clock */
  int n_tasks;                 /* hello */
  gw_wire_task tasks[GW_WIRE_MAX_TASKS];
  int n_params; /* hello: every parameter the service reads, resolved */
  gw_wire_param params[GW_WIRE_MAX_PARAMS];
  gw_wire_ports ports; /* step, input: the task's inputs; answer: its outputs */
} gw_wire_msg;

typedef enum {
  GW_WIRE_OK = 0,
  GW_WIRE_MALFORMED = -1,       /* not a message: bad CBOR, wrong shape, missing or bad field */
  GW_WIRE_VERSION_MISMATCH = -2 /* a message, but of another version */
} gw_wire_status;

/* "hello", "step", ...; "?" for a value out of range. */
const char *gw_wire_type_name(gw_msg_type type);

/* Encodes m (its version field is ignored: this end's version is written) into buf. Returns
 * GW_WIRE_OK with *len, or GW_WIRE_MALFORMED with why (too large for cap or for a datagram,
 * a limit exceeded, seq 0). */
gw_wire_status gw_wire_encode(const gw_wire_msg *m, uint8_t *buf, size_t cap, size_t *len,
                              char *why, size_t whylen);

/* Decodes one datagram into m. Sample values go to store (store_cap doubles), which
 * m->ports.values then points into. Returns GW_WIRE_OK, GW_WIRE_VERSION_MISMATCH (m->version
 * and m->type, if it was readable, are set) or GW_WIRE_MALFORMED, with why. */
gw_wire_status gw_wire_decode(gw_wire_msg *m, const uint8_t *data, size_t len, double *store,
                              size_t store_cap, char *why, size_t whylen);

/* 0 if ports has n ports of n_vehicles samples with n_values[p] values each, present where
 * present[p] (NULL: all present); else -1 with why naming the first difference. */
int gw_wire_ports_check(const gw_wire_ports *ports, int n, int n_vehicles, const int *n_values,
                        const int *present, char *why, size_t whylen);

/* ---- sequence numbers ----------------------------------------------------------------------
 * A stream of sequence numbers 1, 2, 3, ...; the receiver classifies each arrival against the
 * last one it accepted. */
typedef enum {
  GW_SEQ_NEXT,      /* last + 1: in order */
  GW_SEQ_GAP,       /* beyond last + 1: in order, but some were lost or are still on the way */
  GW_SEQ_DUPLICATE, /* == last: seen already */
  GW_SEQ_OLD        /* < last: out of order (or an old duplicate) */
} gw_seq_class;

typedef struct {
  uint64_t last; /* last accepted, 0 = none yet */
} gw_wire_seq;

gw_seq_class gw_wire_seq_classify(const gw_wire_seq *s, uint64_t seq);
/* Accepts seq (NEXT or GAP); returns how many numbers were skipped (0 for NEXT). */
uint64_t gw_wire_seq_accept(gw_wire_seq *s, uint64_t seq);

#endif
