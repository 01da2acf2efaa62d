/* gw_wire: every message type survives a round trip exactly; the bytes of a small message are
 * the ones services/gateway/WIRE.md documents; short, garbled, oversized and out-of-version
 * datagrams are rejected with a reason and never crash; sequence numbers are classified. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gw_wire.h"

#define assert_contains(haystack, needle)                                                          \
  do {                                                                                             \
    if (!strstr((haystack), (needle)))                                                             \
      fail_msg("'%s' does not contain '%s'", (haystack), (needle));                                \
  } while (0)

static gw_wire_msg *new_msg(gw_msg_type type) {
  gw_wire_msg *m = calloc(1, sizeof *m);
  assert_non_null(m);
  m->type = type;
  m->session = 0x0123456789abcdefull;
  return m;
}

static uint8_t buf[GW_WIRE_MAX_DATAGRAM];
static double store[GW_WIRE_MAX_PORTS * GW_WIRE_MAX_VALUES * GW_WIRE_MAX_VEHICLES];

static size_t encode(const gw_wire_msg *m) {
  size_t len = 0;
  char why[256] = "";
  gw_wire_status st = gw_wire_encode(m, buf, sizeof buf, &len, why, sizeof why);
  if (st != GW_WIRE_OK) fail_msg("encode: %s", why);
  return len;
}

/* Decodes data; returns the status and leaves the reason in why. */
static gw_wire_status decode(gw_wire_msg *out, const uint8_t *data, size_t len, char *why) {
  why[0] = '\0';
  return gw_wire_decode(out, data, len, store, sizeof store / sizeof store[0], why, 256);
}

static void test_bye_bytes(void **state) {
  (void)state;
  gw_wire_msg *m = new_msg(GW_MSG_BYE);
  m->session = 5;
  size_t len = encode(m);
  /* {"v": 1, "type": "bye", "session": 5}: map(3), then text keys with one-byte heads */
  static const uint8_t want[] = {0xa3, 0x61, 'v',  0x01, 0x64, 't', 'y', 'p', 'e', 0x63, 'b',
                                 'y',  'e',  0x67, 's',  'e',  's', 's', 'i', 'o', 'n',  0x05};
  assert_int_equal(len, sizeof want);
  assert_memory_equal(buf, want, sizeof want);
  free(m);
}

/* A step with inputs of two vehicles: doubles come back bit for bit (also -0, subnormals, NaN). */
static void test_step_round_trip(void **state) {
  (void)state;
  gw_wire_msg *m = new_msg(GW_MSG_STEP), *d = new_msg(GW_MSG_BYE);
  double setpoint[2 * 7], imu[2 * 6];
  for (int i = 0; i < 14; i++)
    setpoint[i] = 0.1 * i - 0.35;
  for (int i = 0; i < 12; i++)
    imu[i] = i % 2 ? 1.0 / 3.0 * i : -(double)i;
  setpoint[3] = -0.0;
  setpoint[5] = 4.9e-324; /* the smallest subnormal */
  imu[11] = NAN;
  m->seq = 42;
  m->task = 1;
  m->tick = 1200;
  m->index = 240;
  m->ports = (gw_wire_ports){2, 2, {1, 1}, {7, 6}, {setpoint, imu}};
  size_t len = encode(m);
  char why[256];
  assert_int_equal(decode(d, buf, len, why), GW_WIRE_OK);
  assert_int_equal(d->type, GW_MSG_STEP);
  assert_int_equal(d->version, GW_WIRE_VERSION);
  assert_true(d->session == 0x0123456789abcdefull);
  assert_int_equal(d->seq, 42);
  assert_int_equal(d->task, 1);
  assert_int_equal(d->tick, 1200);
  assert_int_equal(d->index, 240);
  assert_int_equal(d->initial, 0);
  assert_int_equal(d->ports.n, 2);
  assert_int_equal(d->ports.n_vehicles, 2);
  assert_int_equal(d->ports.n_values[0], 7);
  assert_int_equal(d->ports.n_values[1], 6);
  assert_memory_equal(d->ports.values[0], setpoint, sizeof setpoint);
  assert_memory_equal(d->ports.values[1], imu, sizeof imu);
  int n_values[2] = {7, 6};
  assert_int_equal(gw_wire_ports_check(&d->ports, 2, 2, n_values, NULL, why, sizeof why), 0);
  /* 2 + 6 keys + ... : each float64 takes 9 bytes */
  assert_true(len > 26 * 9);
  free(m);
  free(d);
}

/* An answer of initial outputs: absent ports are null and come back absent. */
static void test_answer_with_null_port(void **state) {
  (void)state;
  gw_wire_msg *m = new_msg(GW_MSG_ANSWER), *d = new_msg(GW_MSG_BYE);
  double motors[4] = {1000, 2000, 3000, 65535};
  m->seq = 7;
  m->tick = 0;
  m->time_us = 123456;
  m->ports = (gw_wire_ports){2, 1, {0, 1}, {0, 4}, {NULL, motors}};
  size_t len = encode(m);
  char why[256];
  assert_int_equal(decode(d, buf, len, why), GW_WIRE_OK);
  assert_int_equal(d->type, GW_MSG_ANSWER);
  assert_int_equal(d->time_us, 123456);
  assert_int_equal(d->ports.present[0], 0);
  assert_int_equal(d->ports.present[1], 1);
  assert_memory_equal(d->ports.values[1], motors, sizeof motors);
  int n_values[2] = {16, 4}, present[2] = {0, 1}, all[2] = {1, 1};
  assert_int_equal(gw_wire_ports_check(&d->ports, 2, 1, n_values, present, why, sizeof why), 0);
  assert_int_equal(gw_wire_ports_check(&d->ports, 2, 1, n_values, all, why, sizeof why), -1);
  assert_string_equal(why, "port 0 is null, expected samples");
  n_values[1] = 3;
  assert_int_equal(gw_wire_ports_check(&d->ports, 2, 1, n_values, present, why, sizeof why), -1);
  assert_string_equal(why, "port 1: 1 samples of 4 values, expected 1 of 3");
  assert_int_equal(gw_wire_ports_check(&d->ports, 3, 1, n_values, present, why, sizeof why), -1);
  assert_string_equal(why, "2 ports, expected 3");
  free(m);
  free(d);
}

static void test_hello_round_trip(void **state) {
  (void)state;
  gw_wire_msg *m = new_msg(GW_MSG_HELLO), *d = new_msg(GW_MSG_BYE);
  snprintf(m->role, sizeof m->role, "controller");
  m->vehicles = 3;
  m->realtime = 0.5;
  m->n_tasks = 2;
  m->tasks[0] = (gw_wire_task){"attitude", 100, 3, 0, {"Setpoint", "Imu", "Attitude"}, {{0}}};
  m->tasks[1] = (gw_wire_task){"mixer", 240, 1, 1, {"Setpoint"}, {"Motors"}};
  m->n_params = 3;
  m->params[0] = (gw_wire_param){"controller.attitude_source", "estimator"};
  m->params[1] = (gw_wire_param){"run.rows", "3001"};
  m->params[2] = (gw_wire_param){"test.label", ""}; /* empty text survives */
  size_t len = encode(m);
  char why[256];
  assert_int_equal(decode(d, buf, len, why), GW_WIRE_OK);
  assert_int_equal(d->type, GW_MSG_HELLO);
  assert_string_equal(d->role, "controller");
  assert_int_equal(d->vehicles, 3);
  assert_true(d->realtime == 0.5);
  assert_int_equal(d->n_tasks, 2);
  assert_string_equal(d->tasks[0].name, "attitude");
  assert_int_equal(d->tasks[0].rate_hz, 100);
  assert_int_equal(d->tasks[0].n_in, 3);
  assert_string_equal(d->tasks[0].in[2], "Attitude");
  assert_int_equal(d->tasks[0].n_out, 0);
  assert_string_equal(d->tasks[1].out[0], "Motors");
  assert_int_equal(d->n_params, 3);
  assert_string_equal(d->params[0].key, "controller.attitude_source");
  assert_string_equal(d->params[0].value, "estimator");
  assert_string_equal(d->params[2].value, "");
  free(m);
  free(d);
}

static void test_small_messages_round_trip(void **state) {
  (void)state;
  char why[256];
  gw_wire_msg *d = new_msg(GW_MSG_BYE);
  gw_wire_msg *m = new_msg(GW_MSG_NAK);
  m->seq = 9;
  snprintf(m->text, sizeof m->text, "unreadable datagram: truncated");
  assert_int_equal(decode(d, buf, encode(m), why), GW_WIRE_OK);
  assert_int_equal(d->type, GW_MSG_NAK);
  assert_int_equal(d->seq, 9);
  assert_string_equal(d->text, "unreadable datagram: truncated");
  m->type = GW_MSG_ERROR;
  m->seq = 0; /* an error need not name a request */
  assert_int_equal(decode(d, buf, encode(m), why), GW_WIRE_OK);
  assert_int_equal(d->type, GW_MSG_ERROR);
  assert_int_equal(d->seq, 0);
  m->type = GW_MSG_WELCOME;
  snprintf(m->text, sizeof m->text, "cfsim-device controller");
  assert_int_equal(decode(d, buf, encode(m), why), GW_WIRE_OK);
  assert_int_equal(d->type, GW_MSG_WELCOME);
  assert_string_equal(d->text, "cfsim-device controller");
  m->type = GW_MSG_STEP;
  m->seq = 1;
  m->initial = 1;
  m->ports.n = 0;
  assert_int_equal(decode(d, buf, encode(m), why), GW_WIRE_OK);
  assert_int_equal(d->initial, 1);
  assert_int_equal(d->ports.n, 0);
  free(m);
  free(d);
}

/* Every proper prefix of a message is refused as truncated; nothing is read past the end. */
static void test_every_prefix_is_refused(void **state) {
  (void)state;
  gw_wire_msg *m = new_msg(GW_MSG_STEP), *d = new_msg(GW_MSG_BYE);
  double v[7] = {1, 2, 3, 4, 5, 6, 7};
  m->seq = 3;
  m->ports = (gw_wire_ports){1, 1, {1}, {7}, {v}};
  size_t len = encode(m);
  char why[256];
  for (size_t n = 0; n < len; n++) {
    uint8_t *copy = malloc(n ? n : 1); /* exactly n bytes, so ASan sees any overread */
    memcpy(copy, buf, n);
    gw_wire_status st = decode(d, copy, n, why);
    free(copy);
    if (st != GW_WIRE_MALFORMED) fail_msg("prefix of %zu/%zu bytes accepted", n, len);
    if (n > 0 && !strstr(why, "truncated")) fail_msg("prefix %zu: '%s'", n, why);
  }
  assert_int_equal(decode(d, buf, len, why), GW_WIRE_OK);
  free(m);
  free(d);
}

/* Random bytes, and valid messages with random bytes flipped: refused or decoded, never a
 * crash (run under ASan/UBSan in the sanitizer build). */
static void test_garbage_never_crashes(void **state) {
  (void)state;
  gw_wire_msg *m = new_msg(GW_MSG_ANSWER), *d = new_msg(GW_MSG_BYE);
  double v[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  m->seq = 11;
  m->ports = (gw_wire_ports){2, 2, {1, 0}, {4, 0}, {v, NULL}};
  size_t len = encode(m);
  uint8_t good[512];
  memcpy(good, buf, len);
  uint64_t x = 0x9e3779b97f4a7c15ull;
  int refused = 0;
  char why[256];
  for (int round = 0; round < 20000; round++) {
    uint8_t data[512];
    size_t n;
    if (round % 2) {
      n = len;
      memcpy(data, good, len);
      for (int flips = 0; flips < 3; flips++) {
        x = x * 6364136223846793005ull + 1442695040888963407ull;
        data[(x >> 33) % len] ^= (uint8_t)(1u << ((x >> 20) % 8));
      }
    } else {
      x = x * 6364136223846793005ull + 1442695040888963407ull;
      n = 1 + (x >> 33) % sizeof data;
      for (size_t i = 0; i < n; i++) {
        x = x * 6364136223846793005ull + 1442695040888963407ull;
        data[i] = (uint8_t)(x >> 56);
      }
    }
    gw_wire_status st = decode(d, data, n, why);
    if (st != GW_WIRE_OK) {
      refused++;
      assert_true(why[0] != '\0'); /* always a reason */
    }
  }
  /* every random datagram and most flipped ones are refused (a flip in a value is still a
   * message) */
  assert_true(refused >= 10000);
  free(m);
  free(d);
}

#define BYTES(...) (const uint8_t[]){__VA_ARGS__}, sizeof((const uint8_t[]){__VA_ARGS__})

/* Hand-made datagrams, each wrong in one way, and the reason given. */
static void test_malformed_reasons(void **state) {
  (void)state;
  /* building blocks: "v": 1 and "type": "bye" */
#define V1 0x61, 'v', 0x01
#define TYPE_BYE 0x64, 't', 'y', 'p', 'e', 0x63, 'b', 'y', 'e'
#define SESSION1 0x67, 's', 'e', 's', 's', 'i', 'o', 'n', 0x01
#define TYPE_STEP 0x64, 't', 'y', 'p', 'e', 0x64, 's', 't', 'e', 'p'
  const struct {
    const char *name;
    const uint8_t *data;
    size_t len;
    const char *reason;
  } cases[] = {
      {"an array", BYTES(0x83, 1, 2, 3), "message: expected map, found array"},
      {"empty map", BYTES(0xa0), "empty map: no version field"},
      {"version not first", BYTES(0xa3, TYPE_BYE, V1, SESSION1), "the first key is 'type'"},
      {"integer key", BYTES(0xa1, 0x01, 0x01), "message key: expected text"},
      {"a count it cannot hold", BYTES(0xbb, 0, 0, 0, 1, 0, 0, 0, 0, V1), "claims 4294967296"},
      {"no type", BYTES(0xa2, V1, SESSION1), "no message type"},
      {"unknown type", BYTES(0xa2, V1, 0x64, 't', 'y', 'p', 'e', 0x63, 'f', 'o', 'o'),
       "unknown message type 'foo'"},
      {"missing session", BYTES(0xa2, V1, TYPE_BYE), "bye message without 'session'"},
      {"duplicate key", BYTES(0xa4, V1, TYPE_BYE, SESSION1, SESSION1),
       "key 'session' appears twice"},
      {"trailing bytes", BYTES(0xa3, V1, TYPE_BYE, SESSION1, 0x00), "1 bytes after the message"},
      {"indefinite map", BYTES(0xbf, V1, 0xff), "indefinite-length item at byte 0"},
      {"session as text",
       BYTES(0xa3, V1, TYPE_BYE, 0x67, 's', 'e', 's', 's', 'i', 'o', 'n', 0x61, 'x'),
       "session: expected unsigned integer, found text"},
      {"field of another type", BYTES(0xa4, V1, TYPE_BYE, SESSION1, 0x63, 's', 'e', 'q', 0x01),
       "bye message with 'seq', which it does not carry"},
      {"seq 0", BYTES(0xa4, V1, TYPE_STEP, SESSION1, 0x63, 's', 'e', 'q', 0x00),
       "seq 0 is not used"},
      {"step without ports",
       BYTES(0xa7, V1, TYPE_STEP, SESSION1, 0x63, 's', 'e', 'q', 0x01, 0x64, 't', 'a', 's', 'k',
             0x00, 0x64, 't', 'i', 'c', 'k', 0x00, 0x65, 'i', 'n', 'd', 'e', 'x', 0x00),
       "step message without 'ports'"},
      {"task out of range", BYTES(0xa4, V1, TYPE_STEP, SESSION1, 0x64, 't', 'a', 's', 'k', 0x09),
       "task = 9: out of range (max 3)"},
      {"ports of different vehicle counts",
       BYTES(0xa4, V1, TYPE_BYE, SESSION1, 0x65, 'p', 'o', 'r', 't', 's', 0x82, 0x81, 0x81, 0x01,
             0x82, 0x81, 0x01, 0x81, 0x01),
       "port 1: 2 samples"},
      {"a sample value that is text",
       BYTES(0xa4, V1, TYPE_BYE, SESSION1, 0x65, 'p', 'o', 'r', 't', 's', 0x81, 0x81, 0x81, 0x61,
             'x'),
       "sample value: expected a number"},
      {"a value in CBOR that does not exist", BYTES(0xa2, V1, 0x64, 't', 'y', 'p', 'e', 0x1c),
       "invalid CBOR at byte 9"},
      {"deep nesting in an unknown key",
       BYTES(0xa2, V1, 0x61, 'z', 0x81, 0x81, 0x81, 0x81, 0x81, 0x81, 0x81, 0x81, 0x81, 0x81, 0x00),
       "nested deeper than 8 levels"},
  };
  gw_wire_msg *d = new_msg(GW_MSG_BYE);
  char why[256];
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    gw_wire_status st = decode(d, cases[i].data, cases[i].len, why);
    if (st != GW_WIRE_MALFORMED) fail_msg("%s: accepted (status %d)", cases[i].name, (int)st);
    if (!strstr(why, cases[i].reason))
      fail_msg("%s: reason '%s', expected '%s'", cases[i].name, why, cases[i].reason);
  }
  free(d);
}

/* A message of version 2 is named as such, with its type, however the rest looks. */
static void test_version_mismatch(void **state) {
  (void)state;
  static const uint8_t v2[] = {
      0xa3, 0x61, 'v', 0x02, 0x64, 't', 'y', 'p', 'e', 0x64,
      's',  't',  'e', 'p',  0x63, 'n', 'e', 'w', 0xf5}; /* "new": true, unknown here */
  gw_wire_msg *d = new_msg(GW_MSG_BYE);
  char why[256];
  assert_int_equal(decode(d, v2, sizeof v2, why), GW_WIRE_VERSION_MISMATCH);
  assert_int_equal(d->version, 2);
  assert_int_equal(d->type, GW_MSG_STEP);
  assert_string_equal(why, "wire version 2, this end speaks version 1");
  free(d);
}

/* Keys this version does not know are skipped (a newer minor addition); other encoders may
 * shorten floats (half, single) or write whole numbers as integers. */
static void test_lenient_reading(void **state) {
  (void)state;
  static const uint8_t msg[] = {
      0xa8, 0x61, 'v',  0x01, 0x64, 't',  'y',  'p',  'e',  0x66, 'a',  'n',  's',
      'w',  'e',  'r',  0x67, 's',  'e',  's',  's',  'i',  'o',  'n',  0x18, 0x2a, /* session 42 */
      0x63, 's',  'e',  'q',  0x01, 0x64, 't',  'a',  's',  'k',  0x00,       /* seq 1, task 0 */
      0x64, 't',  'i',  'c',  'k',  0x00,                                     /* tick 0 */
      0x66, 'f',  'u',  't',  'u',  'r',  'e',  0x82, 0xa1, 0x01, 0x02, 0x40, /* [{1: 2}, h''] */
      0x65, 'p',  'o',  'r',  't',  's',  0x81, 0x81, 0x84, /* one port, one sample of 4 values */
      0xf9, 0x3e, 0x00,                                     /* half 1.5 */
      0xfa, 0xc0, 0x20, 0x00, 0x00,                         /* single -2.5 */
      0x19, 0x03, 0xe8,                                     /* 1000 */
      0x38, 0x63};                                          /* -100 */
  gw_wire_msg *d = new_msg(GW_MSG_STEP);
  char why[256];
  assert_int_equal(decode(d, msg, sizeof msg, why), GW_WIRE_OK);
  assert_int_equal(d->session, 42);
  assert_int_equal(d->ports.n_values[0], 4);
  const double want[4] = {1.5, -2.5, 1000, -100};
  assert_memory_equal(d->ports.values[0], want, sizeof want);
  free(d);
}

static void test_encode_limits(void **state) {
  (void)state;
  gw_wire_msg *m = new_msg(GW_MSG_ANSWER);
  static double big[GW_WIRE_MAX_VEHICLES * GW_WIRE_MAX_VALUES];
  size_t len;
  char why[256];
  m->seq = 1;
  m->ports.n = 8;
  m->ports.n_vehicles = GW_WIRE_MAX_VEHICLES;
  for (int k = 0; k < 8; k++) {
    m->ports.present[k] = 1;
    m->ports.n_values[k] = GW_WIRE_MAX_VALUES;
    m->ports.values[k] = big;
  }
  /* 8 x 256 x 32 float64 = 590 kB: more than a datagram */
  assert_int_equal(gw_wire_encode(m, buf, sizeof buf, &len, why, sizeof why), GW_WIRE_MALFORMED);
  assert_string_equal(why, "answer message does not fit in 65507 bytes");
  m->ports.n_vehicles = GW_WIRE_MAX_VEHICLES + 1;
  assert_int_equal(gw_wire_encode(m, buf, sizeof buf, &len, why, sizeof why), GW_WIRE_MALFORMED);
  assert_contains(why, "limits are 8 and 256");
  m->ports.n_vehicles = 1;
  m->seq = 0;
  assert_int_equal(gw_wire_encode(m, buf, sizeof buf, &len, why, sizeof why), GW_WIRE_MALFORMED);
  assert_contains(why, "seq 0 is not used");
  /* a small buffer: refused, not overrun */
  m->seq = 1;
  assert_int_equal(gw_wire_encode(m, buf, 40, &len, why, sizeof why), GW_WIRE_MALFORMED);
  assert_string_equal(why, "answer message does not fit in 40 bytes");
  free(m);
}

/* The receiver's view of 1 2 3 5 5 4 6: in order, a gap of one, a duplicate, a late one. */
static void test_sequence_numbers(void **state) {
  (void)state;
  gw_wire_seq s = {0};
  assert_int_equal(gw_wire_seq_classify(&s, 1), GW_SEQ_NEXT);
  assert_int_equal(gw_wire_seq_accept(&s, 1), 0);
  assert_int_equal(gw_wire_seq_classify(&s, 2), GW_SEQ_NEXT);
  gw_wire_seq_accept(&s, 2);
  gw_wire_seq_accept(&s, 3);
  assert_int_equal(gw_wire_seq_classify(&s, 5), GW_SEQ_GAP);
  assert_int_equal(gw_wire_seq_accept(&s, 5), 1); /* 4 skipped */
  assert_int_equal(gw_wire_seq_classify(&s, 5), GW_SEQ_DUPLICATE);
  assert_int_equal(gw_wire_seq_classify(&s, 4), GW_SEQ_OLD);
  assert_int_equal(gw_wire_seq_accept(&s, 4), 0); /* an old one does not move the stream back */
  assert_int_equal(s.last, 5);
  assert_int_equal(gw_wire_seq_classify(&s, 6), GW_SEQ_NEXT);
  assert_int_equal(gw_wire_seq_classify(&s, 1000), GW_SEQ_GAP);
  assert_int_equal(gw_wire_seq_accept(&s, 1000), 994);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_bye_bytes),
      cmocka_unit_test(test_step_round_trip),
      cmocka_unit_test(test_answer_with_null_port),
      cmocka_unit_test(test_hello_round_trip),
      cmocka_unit_test(test_small_messages_round_trip),
      cmocka_unit_test(test_every_prefix_is_refused),
      cmocka_unit_test(test_garbage_never_crashes),
      cmocka_unit_test(test_malformed_reasons),
      cmocka_unit_test(test_version_mismatch),
      cmocka_unit_test(test_lenient_reading),
      cmocka_unit_test(test_encode_limits),
      cmocka_unit_test(test_sequence_numbers),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
