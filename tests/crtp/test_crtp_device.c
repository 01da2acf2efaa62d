/* crtp_device, port by port, against the replies read off the firmware's sources (crtpservice.c,
 * platformservice.c, crtp_mem.c, log.c, param_logic.c, crtp_commander_*.c, commander.c,
 * supervisor.c, crtp_commander_high_level.c, crtp_localization_service.c): the exact bytes of
 * every answer, the error codes of the refusals, and the commander's choices. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include <errno.h>
#include <math.h>

#include "crtp_device.h"

#define MAX_REPLIES 64
static crtp_packet replies[MAX_REPLIES];
static int n_replies;

static void capture(void *ctx, const crtp_packet *p) {
  (void)ctx;
  if (n_replies < MAX_REPLIES) replies[n_replies++] = *p;
}

static void fresh(crtp_device *d) {
  n_replies = 0;
  crtp_device_init(d, capture, NULL);
}

/* Sends [data] on port.channel and returns the number of replies it caused. */
static int ask(crtp_device *d, uint8_t port, uint8_t ch, const uint8_t *data, size_t len,
               double now_s) {
  crtp_packet q;
  crtp_packet_init(&q, port, ch, data, len);
  const int before = n_replies;
  crtp_device_packet(d, &q, now_s);
  return n_replies - before;
}

static void assert_reply(int i, uint8_t port, uint8_t ch, const uint8_t *data, size_t len) {
  assert_true(i < n_replies);
  assert_int_equal(replies[i].port, port);
  assert_int_equal(replies[i].channel, ch);
  assert_int_equal(replies[i].len, len);
  assert_memory_equal(replies[i].data, data, len);
}

static void put_f32(uint8_t *b, float f) {
  memcpy(b, &f, 4); /* little-endian test hosts (x86, ARM) */
}
static float get_f32(const uint8_t *b) {
  float f;
  memcpy(&f, b, 4);
  return f;
}

static void test_link_and_platform(void **state) {
  (void)state;
  crtp_device d;
  fresh(&d);
  const uint8_t echo[] = {1, 2, 3};
  assert_int_equal(ask(&d, 15, 0, echo, 3, 0), 1);
  assert_reply(0, 15, 0, echo, 3);
  /* source: "Bitcraze Crazyflie" zero-padded to 30 bytes (cflib's first request) */
  const uint8_t zero = 0;
  assert_int_equal(ask(&d, 15, 1, &zero, 1, 0), 1);
  uint8_t source[30] = "Bitcraze Crazyflie";
  assert_reply(1, 15, 1, source, 30);
  assert_int_equal(ask(&d, 15, 2, echo, 3, 0), 0); /* sink */
  assert_int_equal(ask(&d, 15, 3, NULL, 0, 0), 1); /* null: null */
  assert_reply(2, 15, 3, NULL, 0);
  /* protocol version: an int after the command */
  assert_int_equal(ask(&d, 13, 1, &zero, 1, 0), 1);
  const uint8_t version[] = {0, 12, 0, 0, 0};
  assert_reply(3, 13, 1, version, 5);
  const uint8_t device_type = 2;
  assert_int_equal(ask(&d, 13, 1, &device_type, 1, 0), 1);
  const uint8_t name[] = "\x02"
                         "Crazyflie 2.1";
  assert_reply(4, 13, 1, name, 14);
  const uint8_t unknown = 9;
  assert_int_equal(ask(&d, 13, 1, &unknown, 1, 0), 0); /* the firmware does not answer */
}

static void test_memory(void **state) {
  (void)state;
  crtp_device d;
  fresh(&d);
  const uint8_t count = 1;
  assert_int_equal(ask(&d, 4, 0, &count, 1, 0), 1);
  const uint8_t n[] = {1, 1};
  assert_reply(0, 4, 0, n, 2);
  const uint8_t info_q[] = {2, 0};
  assert_int_equal(ask(&d, 4, 0, info_q, 2, 0), 1);
  const uint8_t info[] = {2, 0, 0x12, 0x00, 0x10, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  assert_reply(1, 4, 0, info, sizeof info);
  /* write 4 bytes at 100, read them back; past the end: EIO */
  const uint8_t w[] = {0, 100, 0, 0, 0, 0xAA, 0xBB, 0xCC, 0xDD};
  assert_int_equal(ask(&d, 4, 2, w, sizeof w, 0), 1);
  const uint8_t w_ok[] = {0, 100, 0, 0, 0, 0};
  assert_reply(2, 4, 2, w_ok, 6);
  const uint8_t r[] = {0, 100, 0, 0, 0, 4};
  assert_int_equal(ask(&d, 4, 1, r, sizeof r, 0), 1);
  const uint8_t r_ok[] = {0, 100, 0, 0, 0, 0, 0xAA, 0xBB, 0xCC, 0xDD};
  assert_reply(3, 4, 1, r_ok, sizeof r_ok);
  const uint8_t w_far[] = {0, 0xFE, 0x0F, 0, 0, 1, 2, 3};
  assert_int_equal(ask(&d, 4, 2, w_far, sizeof w_far, 0), 1);
  const uint8_t w_eio[] = {0, 0xFE, 0x0F, 0, 0, EIO};
  assert_reply(4, 4, 2, w_eio, 6);
}

static void test_log_toc_and_blocks(void **state) {
  (void)state;
  crtp_device d;
  fresh(&d);
  const uint8_t info_q = 3;
  assert_int_equal(ask(&d, 5, 0, &info_q, 1, 0), 1);
  assert_int_equal(replies[0].len, 9);
  assert_int_equal(replies[0].data[1] | (replies[0].data[2] << 8), CDV_N_VARS);
  assert_int_equal(replies[0].data[7], 16);  /* LOG_MAX_BLOCKS */
  assert_int_equal(replies[0].data[8], 128); /* LOG_MAX_OPS */
  const uint8_t item_q[] = {2, 0, 0};
  assert_int_equal(ask(&d, 5, 0, item_q, 3, 0), 1);
  const uint8_t item0[] = "\x02\x00\x00\x07stabilizer\0roll";
  assert_reply(1, 5, 0, item0, sizeof item0); /* (with the string's NUL) */
  const uint8_t past[] = {2, 0xFF, 0x00};
  assert_int_equal(ask(&d, 5, 0, past, 3, 0), 1);
  const uint8_t cmd_only = 2;
  assert_reply(2, 5, 0, &cmd_only, 1);

  /* create block 42 (any u8 id) with stabilizer.roll as cflib sends it: 0x77 (fetch | stored) */
  const uint8_t create[] = {6, 42, 0x77, CDV_STAB_ROLL, 0, 0x72, CDV_MOTOR_M1, 0};
  assert_int_equal(ask(&d, 5, 1, create, sizeof create, 0), 1);
  const uint8_t ok42[] = {6, 42, 0};
  assert_reply(3, 5, 1, ok42, 3);
  assert_int_equal(ask(&d, 5, 1, create, sizeof create, 0), 1);
  const uint8_t exists[] = {6, 42, EEXIST};
  assert_reply(4, 5, 1, exists, 3);
  const uint8_t bad_var[] = {6, 43, 0x77, 0xF0, 0x00};
  ask(&d, 5, 1, bad_var, sizeof bad_var, 0);
  const uint8_t noent[] = {6, 43, ENOENT};
  assert_reply(5, 5, 1, noent, 3);
  /* 7 floats fill 28 > 26 bytes: E2BIG */
  uint8_t big[2 + 7 * 3] = {6, 44};
  for (int i = 0; i < 7; i++)
    big[2 + 3 * i] = 7;
  ask(&d, 5, 1, big, sizeof big, 0);
  const uint8_t e2big[] = {6, 44, E2BIG};
  assert_reply(6, 5, 1, e2big, 3);
  /* start at 10 ms units: data a period later, stamped, float then uint16 */
  const uint8_t start[] = {3, 42, 10};
  ask(&d, 5, 1, start, 3, 1.0);
  const uint8_t started[] = {3, 42, 0};
  assert_reply(7, 5, 1, started, 3);
  d.vars[CDV_STAB_ROLL] = -12.5;
  d.vars[CDV_MOTOR_M1] = 40000.7;
  n_replies = 0;
  crtp_device_send_logs(&d, 1.05, 0x012345);
  assert_int_equal(n_replies, 0); /* not due yet */
  crtp_device_send_logs(&d, 1.11, 0x012345);
  assert_int_equal(n_replies, 1);
  assert_int_equal(replies[0].port, 5);
  assert_int_equal(replies[0].channel, 2);
  assert_int_equal(replies[0].len, 4 + 4 + 2);
  const uint8_t head[] = {42, 0x45, 0x23, 0x01};
  assert_memory_equal(replies[0].data, head, 4);
  assert_true(get_f32(replies[0].data + 4) == -12.5f);
  assert_int_equal(replies[0].data[8] | (replies[0].data[9] << 8), 40000);
  /* unknown command: ENOEXEC; stop and delete of a missing block: ENOENT */
  n_replies = 0;
  const uint8_t unknown[] = {9, 42};
  ask(&d, 5, 1, unknown, 2, 2);
  const uint8_t enoexec[] = {9, 42, ENOEXEC};
  assert_reply(0, 5, 1, enoexec, 3);
  const uint8_t del_missing[] = {2, 7};
  ask(&d, 5, 1, del_missing, 2, 2);
  const uint8_t del_noent[] = {2, 7, ENOENT};
  assert_reply(1, 5, 1, del_noent, 3);
  /* reset, then 16 blocks fit and the 17th is ENOMEM */
  const uint8_t reset = 5;
  ask(&d, 5, 1, &reset, 1, 2);
  const uint8_t reset_ok[] = {5, 0, 0};
  assert_reply(2, 5, 1, reset_ok, 3);
  for (int id = 100; id < 117; id++) {
    const uint8_t c[] = {6, (uint8_t)id, 7, 0, 0};
    ask(&d, 5, 1, c, sizeof c, 2);
    assert_int_equal(replies[n_replies - 1].data[2], id < 116 ? 0 : ENOMEM);
  }
}

static void test_log_type_conversions(void **state) {
  (void)state;
  crtp_device d;
  fresh(&d);
  /* a float variable fetched as int8, uint16, fp16: truncated toward zero as the firmware's C */
  const uint8_t create[] = {
      6, 1, 0x74, CDV_STAB_PITCH, 0, 0x72, CDV_STAB_PITCH, 0, 0x78, CDV_STAB_PITCH, 0};
  ask(&d, 5, 1, create, sizeof create, 0);
  assert_int_equal(replies[0].data[2], 0);
  const uint8_t start[] = {3, 1, 1};
  ask(&d, 5, 1, start, 3, 0);
  d.vars[CDV_STAB_PITCH] = -3.75;
  n_replies = 0;
  crtp_device_send_logs(&d, 1.0, 0);
  assert_int_equal(n_replies, 1);
  assert_int_equal(replies[0].len, 4 + 1 + 2 + 2);
  assert_int_equal((int8_t)replies[0].data[4], -3);
  assert_int_equal(replies[0].data[5] | (replies[0].data[6] << 8), 0xFFFD); /* (uint16)-3 */
  assert_int_equal(replies[0].data[7] | (replies[0].data[8] << 8), 0xC380); /* -3.75 fp16 */
}

/* A raw memory entry (id 0xFFFF) as log.c reads it: accepted (0), its stored type the high
 * nibble, and its value the bytes after the entry in the log task's packet buffer (the firmware
 * points the variable there, not at the address): the create request's own address bytes, then
 * whatever later port 5 requests and replies leave there. The next two entries are skipped. */
static void test_log_raw_memory(void **state) {
  (void)state;
  crtp_device d;
  fresh(&d);
  /* [create, block 1, u16 stored and fetched, 0xFFFF, address 0x20001234, 0, then a TOC entry
   * that the firmware skips with the address] */
  const uint8_t create[] = {6, 1, 0x22, 0xFF, 0xFF, 0x34, 0x12, 0x00, 0x20, 0x77, CDV_EST_X, 0};
  ask(&d, 5, 1, create, sizeof create, 0);
  const uint8_t ok[] = {6, 1, 0};
  assert_reply(0, 5, 1, ok, 3);
  assert_int_equal(d.block[0].n_ops, 1);
  /* started every 10 ms: the START request (3 bytes, the rest of the buffer 0 here) is what
   * the buffer holds, so bytes 5-6 read 0 */
  const uint8_t start[] = {3, 1, 1};
  ask(&d, 5, 1, start, sizeof start, 0);
  n_replies = 0;
  crtp_device_send_logs(&d, 0.01, 0);
  assert_int_equal(n_replies, 1);
  assert_int_equal(replies[0].len, 6);
  assert_int_equal(crtp_get_u16(replies[0].data + 4), 0);
  /* a log TOC item request and its reply ([2, id u16, type, "stabilizer", "roll"]) leave the
   * group name's bytes 1-2 ("ta") where the variable points */
  const uint8_t item_q[] = {2, CDV_STAB_ROLL, 0};
  ask(&d, 5, 0, item_q, 3, 0);
  n_replies = 0;
  crtp_device_send_logs(&d, 0.02, 0);
  assert_int_equal(n_replies, 1);
  assert_int_equal(crtp_get_u16(replies[0].data + 4), 'a' << 8 | 't');
  ask(&d, 5, 1, (const uint8_t[]){4, 1}, 2, 0); /* stop */
  /* a stored type the firmware does not read (0) gives 0; fetched as float */
  const uint8_t create2[] = {6, 2, 0x07, 0xFF, 0xFF, 1, 2, 3, 4};
  ask(&d, 5, 1, create2, sizeof create2, 0);
  const uint8_t start2[] = {8, 2, 0, 0}; /* START_V2, period 0: one sample */
  ask(&d, 5, 1, start2, sizeof start2, 0);
  n_replies = 0;
  crtp_device_send_logs(&d, 0.03, 0);
  assert_int_equal(n_replies, 1);
  assert_int_equal(replies[0].data[0], 2);
  assert_true(get_f32(replies[0].data + 4) == 0.0f);
}

static void test_params(void **state) {
  (void)state;
  crtp_device d;
  fresh(&d);
  double roll_kp = 250.0;
  crtp_device_bind(&d, CDP_RATE_ROLL_KP, &roll_kp);
  const uint8_t item_q[] = {2, CDP_RATE_ROLL_KP, 0};
  ask(&d, 2, 0, item_q, 3, 0);
  const uint8_t item[] = "\x02\x0D\x00\x16pid_rate\0roll_kp"; /* float | persistent (extended) */
  assert_reply(0, 2, 0, item, sizeof item);
  const uint8_t read_q[] = {CDP_RATE_ROLL_KP, 0};
  ask(&d, 2, 1, read_q, 2, 0);
  uint8_t read_r[7] = {CDP_RATE_ROLL_KP, 0, 0};
  put_f32(read_r + 3, 250.0f);
  assert_reply(1, 2, 1, read_r, 7);
  /* a write is answered with the request and changes the model's double */
  uint8_t write_q[6] = {CDP_RATE_ROLL_KP, 0};
  put_f32(write_q + 2, 200.0f);
  ask(&d, 2, 2, write_q, 6, 0);
  assert_reply(2, 2, 2, write_q, 6);
  assert_true(roll_kp == 200.0);
  const uint8_t missing[] = {0xFF, 0x7F};
  ask(&d, 2, 1, missing, 2, 0);
  const uint8_t missing_r[] = {0xFF, 0x7F, ENOENT};
  assert_reply(3, 2, 1, missing_r, 3);
  uint8_t write_missing[6] = {0xFF, 0x7F, 1, 2, 3, 4};
  ask(&d, 2, 2, write_missing, 6, 0);
  const uint8_t wm_r[] = {0xFF, 0x7F, 2}; /* PARAM_NOT_FOUND */
  assert_reply(4, 2, 2, wm_r, 3);
  /* set by name: [0, group, name, type, value] -> [0, group, name, error] */
  uint8_t byname[] = "\x00pid_rate\0roll_kp\0\x06....";
  put_f32(byname + 19, 120.0f);
  ask(&d, 2, 3, byname, 23, 0);
  uint8_t byname_r[] = "\x00pid_rate\0roll_kp\0\x00";
  assert_reply(5, 2, 3, byname_r, 19);
  assert_true(roll_kp == 120.0);
  byname[18] = 0x08; /* the wrong type: EINVAL */
  ask(&d, 2, 3, byname, 23, 0);
  byname_r[18] = EINVAL;
  assert_reply(6, 2, 3, byname_r, 19);
  /* extended type (v2): persistent; default value (v2): the bound value at bind time */
  const uint8_t ext_q[] = {7, CDP_RATE_ROLL_KP, 0};
  ask(&d, 2, 3, ext_q, 3, 0);
  const uint8_t ext_r[] = {7, CDP_RATE_ROLL_KP, 0, 0, 1};
  assert_reply(7, 2, 3, ext_r, 5);
  const uint8_t def_q[] = {8, CDP_RATE_ROLL_KP, 0};
  ask(&d, 2, 3, def_q, 3, 0);
  uint8_t def_r[8] = {8, CDP_RATE_ROLL_KP, 0, 0};
  put_f32(def_r + 4, 250.0f);
  assert_reply(8, 2, 3, def_r, 8);
  const uint8_t ext_core[] = {7, CDP_STAB_CONTROLLER, 0}; /* a core u8: not extended */
  ask(&d, 2, 3, ext_core, 3, 0);
  const uint8_t ext_noent[] = {7, CDP_STAB_CONTROLLER, 0, ENOENT};
  assert_reply(9, 2, 3, ext_noent, 4);
}

static fw_setpoint tick(crtp_device *d, uint64_t *t, double now_s) {
  const double zero[3] = {0, 0, 0};
  fw_setpoint sp;
  crtp_device_setpoint(d, ++*t, now_s, zero, zero, 0.0, &sp);
  return sp;
}

static void rpyt(crtp_device *d, float roll, float pitch, float yaw, uint16_t thrust, double now) {
  uint8_t b[14];
  put_f32(b, roll);
  put_f32(b + 4, pitch);
  put_f32(b + 8, yaw);
  b[12] = (uint8_t)thrust;
  b[13] = (uint8_t)(thrust >> 8);
  ask(d, 3, 0, b, 14, now);
}

static void test_commander_legacy_and_supervisor(void **state) {
  (void)state;
  crtp_device d;
  fresh(&d);
  uint64_t t = 0;
  /* locked until a zero thrust, then capped at 60000; yaw is a rate with the legacy sign */
  rpyt(&d, 5, -3, 20, 40000, 0.0);
  fw_setpoint sp = tick(&d, &t, 0.001);
  assert_true(sp.thrust == 0.0);
  rpyt(&d, 0, 0, 0, 0, 0.01);
  rpyt(&d, 5, -3, 20, 65000, 0.02);
  sp = tick(&d, &t, 0.021);
  assert_true(sp.thrust == 60000.0);
  assert_int_equal(sp.mode.roll, FW_MODE_ABS);
  assert_int_equal(sp.mode.z, FW_MODE_DISABLE);
  assert_int_equal(sp.mode.yaw, FW_MODE_VELOCITY);
  assert_true(sp.attitude_deg[0] == 5.0 && sp.attitude_deg[1] == -3.0);
  assert_true(sp.attitude_rate_dps[2] == -20.0);
  rpyt(&d, 5, -3, 0, 900, 0.03);
  assert_true(tick(&d, &t, 0.031).thrust == 0.0); /* below 1000 */
  /* flying, setpoints stop: level out after 0.5 s (thrust kept), motors off for good after 2 s */
  rpyt(&d, 5, -3, 0, 40000, 0.04);
  d.flying = 1;
  sp = tick(&d, &t, 0.5);
  assert_true(sp.attitude_deg[0] == 5.0);
  sp = tick(&d, &t, 0.6);
  assert_true(sp.attitude_deg[0] == 0.0 && sp.attitude_deg[1] == 0.0 && sp.thrust == 40000.0);
  sp = tick(&d, &t, 2.1);
  assert_true(sp.thrust == 0.0);
  assert_true(d.locked_by_supervisor);
  rpyt(&d, 5, -3, 0, 40000, 2.2);
  assert_true(tick(&d, &t, 2.21).thrust == 0.0);
}

static void test_generic_setpoints(void **state) {
  (void)state;
  crtp_device d;
  fresh(&d);
  uint64_t t = 0;
  uint8_t b[29] = {7}; /* position: x, y, z, yaw deg */
  put_f32(b + 1, 1.0f);
  put_f32(b + 5, -2.0f);
  put_f32(b + 9, 0.5f);
  put_f32(b + 13, 90.0f);
  ask(&d, 7, 0, b, 17, 0);
  fw_setpoint sp = tick(&d, &t, 0.001);
  assert_int_equal(sp.mode.x, FW_MODE_ABS);
  assert_int_equal(sp.mode.z, FW_MODE_ABS);
  assert_int_equal(sp.mode.yaw, FW_MODE_ABS);
  assert_true(sp.position_m[1] == -2.0 && sp.attitude_deg[2] == 90.0);
  b[0] = 10; /* hover: vx, vy body, yaw rate, z */
  ask(&d, 7, 0, b, 17, 0.002);
  sp = tick(&d, &t, 0.003);
  assert_int_equal(sp.mode.x, FW_MODE_VELOCITY);
  assert_true(sp.velocity_body);
  assert_true(sp.velocity_ms[0] == 1.0 && sp.position_m[2] == 90.0);
  b[0] = 8; /* velocity world */
  ask(&d, 7, 0, b, 17, 0.004);
  sp = tick(&d, &t, 0.005);
  assert_int_equal(sp.mode.z, FW_MODE_VELOCITY);
  assert_true(sp.velocity_ms[2] == 0.5 && sp.attitude_rate_dps[2] == 90.0);
  b[0] = 7; /* a wrong length is dropped (the firmware asserts) */
  const uint64_t malformed = d.n.malformed;
  ask(&d, 7, 0, b, 16, 0.006);
  assert_int_equal(d.n.malformed, malformed + 1);
  const uint8_t stop = 0;
  ask(&d, 7, 0, &stop, 1, 0.007);
  sp = tick(&d, &t, 0.008);
  assert_true(sp.thrust == 0.0 && sp.mode.x == FW_MODE_DISABLE && sp.mode.z == FW_MODE_DISABLE);
  assert_true(d.stop_seen);
}

static uint8_t *f32_at(uint8_t *b, float v) {
  put_f32(b, v);
  return b + 4;
}

static void test_high_level_commander(void **state) {
  (void)state;
  crtp_device d;
  fresh(&d);
  uint64_t t = 0;
  /* takeoff 2: [7, mask, height, yaw, use current yaw, duration] -> [7, mask, byte, 0] */
  uint8_t b[30] = {7, 0};
  uint8_t *p = f32_at(b + 2, 1.0f);
  p = f32_at(p, 0.0f);
  *p++ = 1;
  f32_at(p, 2.0f);
  ask(&d, 8, 0, b, 16, 0.0);
  const uint8_t ok[] = {7, 0, 0x00, 0}; /* bytes 1 and 2 of the request, then the result */
  assert_reply(0, 8, 0, ok, 4);
  /* the planner flies it: z(0) = 0, z(1 s) = 0.5 (symmetric polynomial), z(2 s) = 1 */
  fw_setpoint sp;
  for (int i = 0; i < 10; i++)
    sp = tick(&d, &t, 1.0);
  assert_int_equal(sp.mode.z, FW_MODE_ABS);
  assert_int_equal(sp.mode.roll, FW_MODE_DISABLE);
  assert_true(fabs(sp.position_m[2] - 0.5) < 1e-5);
  for (int i = 0; i < 10; i++)
    sp = tick(&d, &t, 2.5);
  assert_true(fabs(sp.position_m[2] - 1.0) < 1e-5 && sp.velocity_ms[2] == 0.0);
  /* a second takeoff while flying: 1 (the planner refuses) */
  ask(&d, 8, 0, b, 16, 2.5);
  assert_int_equal(replies[1].data[3], 1);
  /* go_to 2 to (1, 0, 1) in 2 s: halfway at 1 s */
  uint8_t g[30] = {12, 0, 0, 0};
  p = f32_at(g + 4, 1.0f);
  p = f32_at(p, 0.0f);
  p = f32_at(p, 1.0f);
  p = f32_at(p, 0.0f);
  f32_at(p, 2.0f);
  ask(&d, 8, 0, g, 24, 3.0);
  assert_int_equal(replies[2].data[3], 0);
  for (int i = 0; i < 10; i++)
    sp = tick(&d, &t, 4.0);
  assert_true(fabs(sp.position_m[0] - 0.5) < 1e-5);
  /* a CRTP setpoint outranks it and stops the planner */
  rpyt(&d, 0, 0, 0, 0, 4.1);
  assert_int_equal(d.planner.state, CRTP_PLAN_IDLE);
  /* unknown command: ENOEXEC */
  const uint8_t unknown[] = {99, 0};
  ask(&d, 8, 0, unknown, 2, 4.2);
  const uint8_t enoexec[] = {99, 0, 0, ENOEXEC};
  assert_reply(3, 8, 0, enoexec, 4);
}

/* One linear piece in x from 0 to 1 m over 1 s, uploaded through the trajectory memory. */
static void test_uploaded_trajectory(void **state) {
  (void)state;
  crtp_device d;
  fresh(&d);
  uint64_t t = 0;
  uint8_t piece[132] = {0};
  put_f32(piece + 4 * 1, 1.0f);          /* x = t */
  put_f32(piece + 4 * 16, 0.5f);         /* z = 0.5 */
  put_f32(piece + 4 * 32, 1.0f);         /* duration */
  for (int at = 0; at < 132; at += 24) { /* cflib writes 24 bytes a packet */
    uint8_t w[29] = {0, (uint8_t)at, 0, 0, 0};
    const int n = 132 - at < 24 ? 132 - at : 24;
    memcpy(w + 5, piece + at, (size_t)n);
    ask(&d, 4, 2, w, 5u + (size_t)n, 0);
  }
  const uint8_t define[] = {6, 3, 1, 0, 0, 0, 0, 0, 1}; /* id 3, memory, poly4d, offset 0, 1 */
  ask(&d, 8, 0, define, sizeof define, 0);
  assert_int_equal(replies[n_replies - 1].data[3], 0);
  uint8_t start[30] = {13, 0, 0, 0, 0, 3};
  put_f32(start + 6, 1.0f);
  ask(&d, 8, 0, start, 10, 1.0);
  assert_int_equal(replies[n_replies - 1].data[3], 0);
  fw_setpoint sp;
  for (int i = 0; i < 10; i++)
    sp = tick(&d, &t, 1.25);
  assert_true(fabs(sp.position_m[0] - 0.25) < 1e-6 && fabs(sp.velocity_ms[0] - 1.0) < 1e-6);
  assert_true(fabs(sp.position_m[2] - 0.5) < 1e-6);
  for (int i = 0; i < 10; i++)
    sp = tick(&d, &t, 3.0);
  assert_true(fabs(sp.position_m[0] - 1.0) < 1e-6 && sp.velocity_ms[0] == 0.0); /* held */
  /* a definition past the memory: ENOEXEC at start */
  const uint8_t far[] = {6, 4, 1, 0, 0xF0, 0x0F, 0, 0, 2};
  ask(&d, 8, 0, far, sizeof far, 3.0);
  start[5] = 4;
  ask(&d, 8, 0, start, 10, 3.0);
  assert_int_equal(replies[n_replies - 1].data[3], ENOEXEC);
}

/* Writes bytes into the trajectory memory at offset, 24 bytes a packet as cflib does. */
static void upload(crtp_device *d, const uint8_t *bytes, int n, uint32_t offset) {
  for (int at = 0; at < n; at += 24) {
    const uint32_t addr = offset + (uint32_t)at;
    uint8_t w[29] = {0, (uint8_t)addr, (uint8_t)(addr >> 8), 0, 0};
    const int k = n - at < 24 ? n - at : 24;
    memcpy(w + 5, bytes + at, (size_t)k);
    ask(d, 4, 2, w, 5u + (size_t)k, 0);
  }
}

static void put_i16(uint8_t *b, int v) {
  b[0] = (uint8_t)(v & 0xFF);
  b[1] = (uint8_t)((v >> 8) & 0xFF);
}

/* A cubic Bezier (control points p[0..3]) at s in [0, 1] and its derivative in s: the
 * definition, in double, independent of the code under test. */
static double bezier3(const double p[4], double s, double *d_ds) {
  const double u = 1.0 - s;
  *d_ds = 3.0 * ((p[1] - p[0]) * u * u + 2.0 * (p[2] - p[1]) * u * s + (p[3] - p[2]) * s * s);
  return u * u * u * p[0] + 3.0 * u * u * s * p[1] + 3.0 * u * s * s * p[2] + s * s * s * p[3];
}

/* Spiral (command 11) as plan_spiral_from defines it: a quarter turn counter-clockwise of radius
 * 1 m around the centre to the left of the nose, 0.5 m up, in 2 s, from (0, 0, 1) facing +x:
 * centre (0, 1), end (1, 1, 1.5) facing +y; the speed along the circle r omega at both ends,
 * yaw and z linear (their end rates match their mean rates). */
static void test_spiral(void **state) {
  (void)state;
  const double pi = 3.14159265358979323846;
  crtp_planner pl;
  crtp_planner_init(&pl);
  crtp_traj_eval from;
  memset(&from, 0, sizeof from);
  from.pos[2] = 1.0f;
  assert_int_equal(
      crtp_planner_spiral_from(&pl, &from, 0, 0, (float)(pi / 2), 1.0f, 1.0f, 0.5f, 2.0f, 10.0f),
      0);
  assert_int_equal(pl.state, CRTP_PLAN_FLYING);
  crtp_traj_eval e = crtp_planner_goal(&pl, 10.0f);
  assert_true(fabs(e.pos[0]) < 1e-6 && fabs(e.pos[1]) < 1e-6 && fabs(e.pos[2] - 1.0) < 1e-6);
  assert_true(fabs(e.vel[0] - pi / 4) < 1e-5 && fabs(e.vel[1]) < 1e-5 &&
              fabs(e.vel[2] - 0.25) < 1e-6);
  assert_true(fabs(e.acc[1] - pi * pi / 16) < 1e-4); /* centripetal, toward the centre (+y) */
  e = crtp_planner_goal(&pl, 11.0f);
  assert_true(fabs(e.pos[2] - 1.25) < 1e-5 && fabs(e.yaw - pi / 4) < 1e-5);
  const double r_mid = hypot(e.pos[0] - 0.0, e.pos[1] - 1.0);
  assert_true(fabs(r_mid - 1.0) < 0.01); /* the polynomial stays on the circle within 1 cm */
  e = crtp_planner_goal(&pl, 12.0f);
  assert_true(fabs(e.pos[0] - 1.0) < 1e-5 && fabs(e.pos[1] - 1.0) < 1e-5 &&
              fabs(e.pos[2] - 1.5) < 1e-5);
  assert_true(fabs(e.vel[0]) < 1e-5 && fabs(e.vel[1] - pi / 4) < 1e-5);
  assert_true(fabs(e.yaw - pi / 2) < 1e-5);
  /* sideways, clockwise, half a turn of 0.5 m: the centre is ahead of the nose, (0.5, 0); the
   * end (1, 0) facing -x; the angle is clamped to one turn */
  crtp_planner_init(&pl);
  memset(&from, 0, sizeof from);
  crtp_planner_spiral_from(&pl, &from, 1, 1, (float)pi, 0.5f, 0.5f, 0.0f, 1.0f, 0.0f);
  e = crtp_planner_goal(&pl, 1.0f);
  assert_true(fabs(e.pos[0] - 1.0) < 1e-5 && fabs(e.pos[1]) < 1e-5);
  assert_true(fabs(fabs(e.yaw) - pi) < 1e-5);
  crtp_planner_init(&pl);
  crtp_planner_spiral_from(&pl, &from, 0, 0, 7.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f);
  assert_true(fabs(crtp_planner_goal(&pl, 1.0f).yaw - 2 * pi) < 1e-5);
  /* through the high-level port: [11, mask, sideways, clockwise, angle, r0, r1, ascent,
   * duration] -> [11, mask, sideways, 0] */
  crtp_device d;
  fresh(&d);
  uint64_t t = 0;
  tick(&d, &t, 0.0); /* the planner takes the estimate (the origin) as its start */
  uint8_t b[30] = {11, 0, 0, 0};
  uint8_t *p = f32_at(b + 4, (float)(pi / 2));
  p = f32_at(p, 1.0f);
  p = f32_at(p, 1.0f);
  p = f32_at(p, 0.5f);
  f32_at(p, 2.0f);
  ask(&d, 8, 0, b, 24, 0.0);
  const uint8_t ok[] = {11, 0, 0, 0};
  assert_reply(n_replies - 1, 8, 0, ok, 4);
  fw_setpoint sp;
  for (int i = 0; i < 10; i++)
    sp = tick(&d, &t, 2.0);
  assert_true(fabs(sp.position_m[0] - 1.0) < 1e-5 && fabs(sp.position_m[1] - 1.0) < 1e-5 &&
              fabs(sp.position_m[2] - 0.5) < 1e-5);
  assert_true(fabs(sp.attitude_deg[2] - 90.0) < 1e-3);
}

/* A compressed trajectory (type 1) in the trajectory memory: start (0, 0, 1 m, 0 deg); a linear
 * piece in x to 1 m in 1 s; then 0.5 s with x a cubic Bezier (1, 1.5, 1.8, 2 m), y linear to
 * 0.5 m, yaw linear to 90 deg; then the end (duration 0). Values from the definitions. */
static void test_compressed_trajectory(void **state) {
  (void)state;
  const double pi = 3.14159265358979323846;
  uint8_t m[40] = {0};
  put_i16(m + 4, 1000);                 /* z, mm */
  m[8] = 0x01;                          /* x linear, y z yaw constant */
  put_i16(m + 9, 1000);                 /* 1000 ms */
  put_i16(m + 11, 1000);                /* x -> 1000 mm */
  m[13] = 0x02 | 0x01 << 2 | 0x01 << 6; /* x Bezier 3, y linear, z constant, yaw linear */
  put_i16(m + 14, 500);
  put_i16(m + 16, 1500);
  put_i16(m + 18, 1800);
  put_i16(m + 20, 2000);
  put_i16(m + 22, 500); /* y, mm */
  put_i16(m + 24, 900); /* yaw, 0.1 deg */
  /* m[26..28]: the end (header 0, duration 0) */
  crtp_device d;
  fresh(&d);
  uint64_t t = 0;
  upload(&d, m, 29, 100);
  const uint8_t define[] = {6, 5, 1, 1, 100, 0, 0, 0, 0}; /* id 5, memory, compressed, @100 */
  ask(&d, 8, 0, define, sizeof define, 0);
  assert_int_equal(replies[n_replies - 1].data[3], 0);
  /* timescale other than 1, or reversed: ENOEXEC (the firmware flies neither) */
  uint8_t start[30] = {13, 0, 0, 0, 0, 5};
  put_f32(start + 6, 2.0f);
  ask(&d, 8, 0, start, 10, 1.0);
  assert_int_equal(replies[n_replies - 1].data[3], ENOEXEC);
  put_f32(start + 6, 1.0f);
  start[4] = 1;
  ask(&d, 8, 0, start, 10, 1.0);
  assert_int_equal(replies[n_replies - 1].data[3], ENOEXEC);
  start[4] = 0;
  ask(&d, 8, 0, start, 10, 1.0);
  assert_int_equal(replies[n_replies - 1].data[3], 0);
  assert_true(fabs(d.planner.comp.duration_s - 1.5) < 1e-6);
  fw_setpoint sp;
  for (int i = 0; i < 10; i++)
    sp = tick(&d, &t, 1.5);
  assert_true(fabs(sp.position_m[0] - 0.5) < 1e-5 && fabs(sp.velocity_ms[0] - 1.0) < 1e-5);
  assert_true(fabs(sp.position_m[2] - 1.0) < 1e-6);
  const double px[4] = {1.0, 1.5, 1.8, 2.0};
  for (int k = 1; k <= 4; k++) { /* inside the Bezier piece */
    const double s = k / 5.0, now = 2.0 + 0.5 * s;
    double dx_ds;
    const double x = bezier3(px, s, &dx_ds);
    for (int i = 0; i < 10; i++)
      sp = tick(&d, &t, now);
    assert_true(fabs(sp.position_m[0] - x) < 1e-5);
    assert_true(fabs(sp.velocity_ms[0] - dx_ds / 0.5) < 1e-4);
    assert_true(fabs(sp.position_m[1] - 0.5 * s) < 1e-5 && fabs(sp.velocity_ms[1] - 1.0) < 1e-4);
    assert_true(fabs(sp.attitude_deg[2] - 90.0 * s) < 1e-3);
  }
  /* back in time (a rewind), then past the end: the end, held at rest */
  for (int i = 0; i < 10; i++)
    sp = tick(&d, &t, 1.25);
  assert_true(fabs(sp.position_m[0] - 0.25) < 1e-5);
  for (int i = 0; i < 10; i++)
    sp = tick(&d, &t, 4.0);
  assert_true(fabs(sp.position_m[0] - 2.0) < 1e-5 && fabs(sp.position_m[1] - 0.5) < 1e-5);
  assert_true(sp.velocity_ms[0] == 0.0 && sp.velocity_ms[1] == 0.0);
  assert_true(fabs(sp.attitude_deg[2] - 90.0) < 1e-3);
  (void)pi;
  /* relative: shifted to start where the planner is (its last setpoint, (2, 0.5, 1)) */
  start[2] = 1;
  ask(&d, 8, 0, start, 10, 5.0);
  for (int i = 0; i < 10; i++)
    sp = tick(&d, &t, 5.5);
  assert_true(fabs(sp.position_m[0] - 2.5) < 1e-5 && fabs(sp.position_m[1] - 0.5) < 1e-5 &&
              fabs(sp.position_m[2] - 1.0) < 1e-5);
  /* start coordinates past the memory: ENOEXEC (the firmware would read past it) */
  const uint8_t far[] = {6, 6, 1, 1, 0xFC, 0x0F, 0, 0, 0}; /* offset 4092 */
  ask(&d, 8, 0, far, sizeof far, 6.0);
  start[5] = 6;
  ask(&d, 8, 0, start, 10, 6.0);
  assert_int_equal(replies[n_replies - 1].data[3], ENOEXEC);
}

static void test_localization_and_supervisor(void **state) {
  (void)state;
  crtp_device d;
  fresh(&d);
  uint8_t b[12];
  put_f32(b, 1.5f);
  put_f32(b + 4, -0.5f);
  put_f32(b + 8, 0.25f);
  assert_int_equal(ask(&d, 6, 0, b, 12, 3.0), 0); /* no answer, as the firmware */
  assert_true(d.have_extpos && d.extpos_m[0] == 1.5 && d.extpos_time_s == 3.0);
  assert_true(d.vars[CDV_LOC_Z] == 0.25);
  /* the estimate takes it only with the Kalman filter selected (the firmware's complementary
   * filter drops position measurements) and while it is fresh */
  double pos[3] = {0, 0, 0};
  assert_int_equal(crtp_device_ext_position(&d, 3.05, pos), 0);
  /* kalman.resetEstimation set under the complementary filter waits for the Kalman filter */
  const uint8_t reset[] = {CDP_KALMAN_RESET & 0xFF, CDP_KALMAN_RESET >> 8, 1};
  ask(&d, 2, 2, reset, sizeof reset, 3.0);
  assert_true(crtp_device_param_value(&d, CDP_KALMAN_RESET) == 1);
  /* the switch initialises the Kalman filter: it starts from the frames that come after it
   * (and clears the waiting reset) */
  const uint8_t kalman[] = {CDP_STAB_ESTIMATOR & 0xFF, CDP_STAB_ESTIMATOR >> 8,
                            CRTP_ESTIMATOR_KALMAN};
  ask(&d, 2, 2, kalman, sizeof kalman, 3.0);
  assert_true(crtp_device_param_value(&d, CDP_KALMAN_RESET) == 0);
  assert_int_equal(crtp_device_ext_position(&d, 3.05, pos), 0);
  assert_int_equal(ask(&d, 6, 0, b, 12, 3.0), 0);
  assert_int_equal(crtp_device_ext_position(&d, 3.05, pos), 1);
  assert_true(pos[0] == 1.5 && pos[1] == -0.5 && pos[2] == 0.25);
  assert_int_equal(crtp_device_ext_position(&d, 3.0 + CRTP_EXTPOS_FRESH_S, pos), 0);
  /* writing the estimator it already runs initialises nothing */
  ask(&d, 2, 2, kalman, sizeof kalman, 3.0);
  assert_int_equal(crtp_device_ext_position(&d, 3.05, pos), 1);
  /* a reset while it runs: the frames so far are forgotten, the flag reads 0 again (the
   * firmware's Kalman task clears it), the answer is the request back */
  n_replies = 0;
  ask(&d, 2, 2, reset, sizeof reset, 3.0);
  assert_reply(0, 2, 2, reset, sizeof reset);
  assert_true(crtp_device_param_value(&d, CDP_KALMAN_RESET) == 0);
  assert_int_equal(crtp_device_ext_position(&d, 3.05, pos), 0);
  /* the pose (generic channel, type 8): position and quaternion */
  uint8_t pose[29] = {8};
  const float pv[7] = {0.1f, 0.2f, 0.3f, 0.0f, 0.0f, 0.7071068f, 0.7071068f};
  for (int k = 0; k < 7; k++)
    put_f32(pose + 1 + 4 * k, pv[k]);
  assert_int_equal(ask(&d, 6, 1, pose, sizeof pose, 4.0), 0);
  assert_int_equal(crtp_device_ext_position(&d, 4.01, pos), 1);
  assert_true(pos[2] == (double)0.3f && d.vars[CDV_LOC_QW] == (double)0.7071068f);
  /* the deprecated emergency stop of the generic channel locks, as the supervisor port's */
  const uint8_t estop = 3;
  assert_int_equal(ask(&d, 6, 1, &estop, 1, 4.0), 0);
  assert_true(d.locked_by_supervisor);
  d.locked_by_supervisor = 0;
  n_replies = 0;
  const uint8_t bits = 0x0C;
  assert_int_equal(ask(&d, 9, 0, &bits, 1, 3.0), 1);
  /* armed, auto-armed, can fly, high-level idle (trajectory finished) */
  const uint8_t bits_r[] = {0x8C, 0x0F, 0x02};
  assert_reply(0, 9, 0, bits_r, 3);
  const uint8_t arm[] = {1, 1};
  ask(&d, 9, 1, arm, 2, 3.0);
  const uint8_t arm_r[] = {0x81, 1, 1};
  assert_reply(1, 9, 1, arm_r, 3);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_link_and_platform),
      cmocka_unit_test(test_memory),
      cmocka_unit_test(test_log_toc_and_blocks),
      cmocka_unit_test(test_log_type_conversions),
      cmocka_unit_test(test_log_raw_memory),
      cmocka_unit_test(test_params),
      cmocka_unit_test(test_commander_legacy_and_supervisor),
      cmocka_unit_test(test_generic_setpoints),
      cmocka_unit_test(test_high_level_commander),
      cmocka_unit_test(test_uploaded_trajectory),
      cmocka_unit_test(test_spiral),
      cmocka_unit_test(test_compressed_trajectory),
      cmocka_unit_test(test_localization_and_supervisor),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
