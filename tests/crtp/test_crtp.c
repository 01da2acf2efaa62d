/* The CRTP codec against layouts worked out by hand from docs/model/cf2-firmware.md section 11
 * and 4.3. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "crtp.h"

static void test_header(void **state) {
  (void)state;
  /* port << 4 | link bits (3) << 2 | channel */
  assert_int_equal(crtp_header(CRTP_PORT_SETPOINT, 0), 0x3C);
  assert_int_equal(crtp_header(CRTP_PORT_LOG, CRTP_CH_LOG_DATA), 0x5E);
  assert_int_equal(crtp_header(CRTP_PORT_PARAM, CRTP_CH_PARAM_READ), 0x2D);
  assert_int_equal(crtp_header(CRTP_PORT_LINK, 3), 0xFF);
  crtp_packet p;
  const uint8_t null_f3[] = {0xF3};
  assert_int_equal(crtp_decode(null_f3, 1, &p), 0);
  assert_int_equal(p.port, 15);
  assert_int_equal(p.channel, 3);
  assert_int_equal(p.link_bits, 0);
  assert_int_equal(p.len, 0);
  assert_true(crtp_is_null(&p));
  const uint8_t log_data[] = {0x5E, 7, 1, 2, 3};
  assert_int_equal(crtp_decode(log_data, sizeof log_data, &p), 0);
  assert_int_equal(p.port, 5);
  assert_int_equal(p.channel, 2);
  assert_int_equal(p.len, 4);
  assert_false(crtp_is_null(&p));
  uint8_t out[CRTP_MAX_PACKET];
  assert_int_equal(crtp_encode(&p, out, sizeof out), 5);
  assert_memory_equal(out, log_data, 5);
  assert_int_equal(crtp_encode(&p, out, 4), 0); /* does not fit */
}

static void test_decode_rejects(void **state) {
  (void)state;
  uint8_t big[40] = {0x3C};
  crtp_packet p;
  assert_int_equal(crtp_decode(big, 0, &p), -1);
  assert_int_equal(crtp_decode(NULL, 3, &p), -1);
  assert_int_equal(crtp_decode(big, 32, &p), -1); /* 1 + 31 payload bytes */
  assert_int_equal(crtp_decode(big, 31, &p), 0);
  assert_int_equal(p.len, 30);
}

static void test_rpyt_layout(void **state) {
  (void)state;
  crtp_packet p;
  crtp_rpyt sp = {1.0f, -2.0f, 0.5f, 0x1234};
  crtp_rpyt_encode(&p, &sp);
  /* 1.0f = 0x3F800000, -2.0f = 0xC0000000, 0.5f = 0x3F000000, little-endian; thrust u16 LE */
  const uint8_t want[] = {0x3C, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00,
                          0xC0, 0x00, 0x00, 0x00, 0x3F, 0x34, 0x12};
  uint8_t out[CRTP_MAX_PACKET];
  assert_int_equal(crtp_encode(&p, out, sizeof out), sizeof want);
  assert_memory_equal(out, want, sizeof want);
  crtp_packet q;
  crtp_rpyt back;
  assert_int_equal(crtp_decode(want, sizeof want, &q), 0);
  assert_int_equal(crtp_rpyt_decode(&q, &back), 0);
  assert_true(back.roll_deg == 1.0f && back.pitch_deg == -2.0f && back.yaw == 0.5f);
  assert_int_equal(back.thrust, 0x1234);
  q.len = 13; /* short */
  assert_int_equal(crtp_rpyt_decode(&q, &back), -1);
}

static void test_rpyt_limits(void **state) {
  (void)state;
  crtp_rpyt_limits lim = {20, 400, 65535};
  crtp_rpyt sp;
  assert_int_equal(crtp_rpyt_make(&lim, 5, -5, 0, 30000.4, &sp), 0); /* rounding is no clamp */
  assert_int_equal(sp.thrust, 30000);
  assert_int_equal(crtp_rpyt_make(&lim, 5, -5, 0, 30000, &sp), 0);
  assert_int_equal(crtp_rpyt_make(&lim, 25, -30, 500, 70000, &sp), 4);
  assert_true(sp.roll_deg == 20.0f && sp.pitch_deg == -20.0f && sp.yaw == 400.0f);
  assert_int_equal(sp.thrust, 65535);
  assert_int_equal(crtp_rpyt_make(&lim, 0.0 / 0.0, 0, 0, -5, &sp), 2);
  assert_true(sp.roll_deg == 0.0f);
  assert_int_equal(sp.thrust, 0);
}

static void test_stop(void **state) {
  (void)state;
  crtp_packet p;
  crtp_stop_encode(&p);
  uint8_t out[4];
  assert_int_equal(crtp_encode(&p, out, sizeof out), 2);
  assert_int_equal(out[0], 0x7C); /* port 7, channel 0 */
  assert_int_equal(out[1], 0x00); /* type 0: stop */
  assert_true(crtp_is_stop(&p));
}

/* The high-level commands as crtp_commander_high_level.c's packed structs lay them out: go_to_2
 * is [12, mask, relative, linear, x, y, z, yaw, duration] (1 + 3 + 5 x 4 = 24 bytes), stop
 * [3, mask]; the answer [cmd, byte 1, byte 2, result]. */
static void test_high_level(void **state) {
  (void)state;
  crtp_packet p;
  const crtp_hl_go_to g = {0, 0, 1, {1.0f, -2.0f, 0.5f}, 1.5707964f, 0.25f};
  crtp_hl_go_to_encode(&p, &g);
  uint8_t buf[CRTP_MAX_PACKET];
  const uint8_t expect[] = {0x8C, 12,   0,    0,    1,    0x00, 0x00, 0x80, 0x3F,
                            0x00, 0x00, 0x00, 0xC0, 0x00, 0x00, 0x00, 0x3F, 0xDB,
                            0x0F, 0xC9, 0x3F, 0x00, 0x00, 0x80, 0x3E};
  assert_int_equal(crtp_encode(&p, buf, sizeof buf), sizeof expect);
  assert_memory_equal(buf, expect, sizeof expect);
  crtp_hl_stop_encode(&p, 5);
  const uint8_t stop[] = {0x8C, 3, 5};
  assert_int_equal(crtp_encode(&p, buf, sizeof buf), sizeof stop);
  assert_memory_equal(buf, stop, sizeof stop);
  crtp_hl_reply r;
  const uint8_t ans[] = {12, 0, 0, 1};
  crtp_packet_init(&p, CRTP_PORT_SETPOINT_HL, 0, ans, 4);
  assert_int_equal(crtp_hl_reply_parse(&p, &r), 0);
  assert_true(r.cmd == 12 && r.result == 1);
  crtp_packet_init(&p, CRTP_PORT_SETPOINT_HL, 0, ans, 3);
  assert_int_equal(crtp_hl_reply_parse(&p, &r), -1);
}

static void test_crc32(void **state) {
  (void)state;
  /* the standard CRC-32 check value */
  assert_int_equal(crtp_crc32(0, "123456789", 9), 0xCBF43926u);
  /* continuing equals one pass */
  uint32_t a = crtp_crc32(crtp_crc32(0, "1234", 4), "56789", 5);
  assert_int_equal(a, 0xCBF43926u);
  assert_int_equal(crtp_crc32(0, "", 0), 0);
}

static void test_log_values(void **state) {
  (void)state;
  double v;
  const uint8_t b[] = {0x34, 0x12, 0xFF, 0xFF, 0x00, 0x00, 0x80, 0x3F};
  assert_int_equal(crtp_log_value_decode(CRTP_LOG_UINT8, b, 1, &v), 1);
  assert_true(v == 0x34);
  assert_int_equal(crtp_log_value_decode(CRTP_LOG_UINT16, b, 2, &v), 2);
  assert_true(v == 0x1234);
  assert_int_equal(crtp_log_value_decode(CRTP_LOG_INT16, b + 2, 2, &v), 2);
  assert_true(v == -1);
  assert_int_equal(crtp_log_value_decode(CRTP_LOG_INT8, b + 2, 1, &v), 1);
  assert_true(v == -1);
  assert_int_equal(crtp_log_value_decode(CRTP_LOG_UINT32, b, 4, &v), 4);
  assert_true(v == 0xFFFF1234u);
  assert_int_equal(crtp_log_value_decode(CRTP_LOG_INT32, b, 4, &v), 4);
  assert_true(v == (double)(int32_t)0xFFFF1234u);
  assert_int_equal(crtp_log_value_decode(CRTP_LOG_FLOAT, b + 4, 4, &v), 4);
  assert_true(v == 1.0);
  assert_int_equal(crtp_log_value_decode(CRTP_LOG_FLOAT, b + 4, 3, &v), -1); /* short */
  assert_int_equal(crtp_log_value_decode(9, b, 8, &v), -1);                  /* no such type */
  assert_int_equal(crtp_log_value_decode(0, b, 8, &v), -1);
  /* fp16: 0x3C00 = 1, 0xC000 = -2, 0x7BFF = 65504, 0x0001 = 2^-24 */
  const uint8_t h[] = {0x00, 0x3C, 0x00, 0xC0, 0xFF, 0x7B, 0x01, 0x00};
  assert_int_equal(crtp_log_value_decode(CRTP_LOG_FP16, h, 2, &v), 2);
  assert_true(v == 1.0);
  crtp_log_value_decode(CRTP_LOG_FP16, h + 2, 2, &v);
  assert_true(v == -2.0);
  crtp_log_value_decode(CRTP_LOG_FP16, h + 4, 2, &v);
  assert_true(v == 65504.0);
  crtp_log_value_decode(CRTP_LOG_FP16, h + 6, 2, &v);
  assert_true(v == 1.0 / 16777216.0);
  assert_int_equal(crtp_double_to_fp16(1.0), 0x3C00);
  assert_int_equal(crtp_double_to_fp16(-2.0), 0xC000);
  assert_int_equal(crtp_double_to_fp16(65504.0), 0x7BFF);
  /* encode saturates integer types */
  uint8_t e[4];
  assert_int_equal(crtp_log_value_encode(CRTP_LOG_UINT8, 300, e, 4), 1);
  assert_int_equal(e[0], 255);
  assert_int_equal(crtp_log_value_encode(CRTP_LOG_INT16, -1, e, 4), 2);
  assert_int_equal(e[0], 0xFF);
  assert_int_equal(e[1], 0xFF);
}

static void test_log_data_block(void **state) {
  (void)state;
  /* block 2, timestamp 0x030201 ms, then a float 1.0, a u16 0x1234 and an i8 -1 */
  const uint8_t dgram[] = {0x5E, 2, 0x01, 0x02, 0x03, 0x00, 0x00, 0x80, 0x3F, 0x34, 0x12, 0xFF};
  crtp_packet p;
  crtp_log_data d;
  assert_int_equal(crtp_decode(dgram, sizeof dgram, &p), 0);
  assert_int_equal(crtp_log_data_parse(&p, &d), 0);
  assert_int_equal(d.block, 2);
  assert_int_equal(d.timestamp_ms, 0x030201);
  assert_int_equal(d.n_values_bytes, 7);
  const uint8_t types[] = {CRTP_LOG_FLOAT, CRTP_LOG_UINT16, CRTP_LOG_INT8};
  double v[3];
  assert_int_equal(crtp_log_block_decode(&d, types, 3, v), 0);
  assert_true(v[0] == 1.0 && v[1] == 0x1234 && v[2] == -1);
  assert_int_equal(crtp_log_block_decode(&d, types, 2, v), -1); /* a byte left over */
  const uint8_t more[] = {CRTP_LOG_FLOAT, CRTP_LOG_UINT16, CRTP_LOG_INT16};
  assert_int_equal(crtp_log_block_decode(&d, more, 3, v), -1); /* a byte short */
  p.len = 3;
  assert_int_equal(crtp_log_data_parse(&p, &d), -1);
}

static void test_toc(void **state) {
  (void)state;
  /* info: [0x03, count 0x0102, crc 0xDDCCBBAA, 16 blocks, 128 ops] */
  const uint8_t info[] = {0x5C, 0x03, 0x02, 0x01, 0xAA, 0xBB, 0xCC, 0xDD, 16, 128};
  crtp_packet p;
  crtp_toc_info ti;
  assert_int_equal(crtp_decode(info, sizeof info, &p), 0);
  assert_int_equal(crtp_toc_info_parse(&p, 1, &ti), 0);
  assert_int_equal(ti.count, 0x0102);
  assert_int_equal(ti.crc, 0xDDCCBBAAu);
  assert_int_equal(ti.max_blocks, 16);
  assert_int_equal(ti.max_ops, 128);
  crtp_packet r;
  crtp_toc_info_reply(&r, CRTP_PORT_LOG, &ti, 1);
  uint8_t out[CRTP_MAX_PACKET];
  assert_int_equal(crtp_encode(&r, out, sizeof out), sizeof info);
  assert_memory_equal(out, info, sizeof info);
  p.len = 8;
  assert_int_equal(crtp_toc_info_parse(&p, 1, &ti), -1);
  /* item: [0x02, id 5, type float, "stateEstimate\0", "x\0"] */
  const uint8_t item[] = {0x5C, 0x02, 0x05, 0x00, 0x07, 's', 't', 'a', 't', 'e', 'E',
                          's',  't',  'i',  'm',  'a',  't', 'e', 0,   'x', 0};
  crtp_toc_item it;
  assert_int_equal(crtp_decode(item, sizeof item, &p), 0);
  assert_int_equal(crtp_toc_item_parse(&p, &it), 0);
  assert_int_equal(it.id, 5);
  assert_int_equal(it.type, CRTP_LOG_FLOAT);
  assert_string_equal(it.group, "stateEstimate");
  assert_string_equal(it.name, "x");
  assert_int_equal(crtp_toc_item_reply(&r, CRTP_PORT_LOG, &it), 0);
  assert_int_equal(crtp_encode(&r, out, sizeof out), sizeof item);
  assert_memory_equal(out, item, sizeof item);
  p.len--; /* the name's NUL is missing */
  assert_int_equal(crtp_toc_item_parse(&p, &it), -1);
  p.len = 5 + 14; /* no name at all */
  assert_int_equal(crtp_toc_item_parse(&p, &it), -1);
}

static void test_log_control(void **state) {
  (void)state;
  crtp_log_entry e[2] = {{CRTP_LOG_FLOAT, 0x0102}, {CRTP_LOG_UINT16, 3}};
  crtp_packet p;
  assert_int_equal(crtp_log_create_request(&p, 1, e, 2), 0);
  uint8_t out[CRTP_MAX_PACKET];
  const uint8_t want[] = {0x5D, 0x06, 1, 7, 0x02, 0x01, 2, 3, 0};
  assert_int_equal(crtp_encode(&p, out, sizeof out), sizeof want);
  assert_memory_equal(out, want, sizeof want);
  crtp_log_entry many[10] = {{0}};
  assert_int_equal(crtp_log_create_request(&p, 1, many, 10), -1);
  crtp_log_start_request(&p, 1, 10); /* START: period in 10 ms units */
  const uint8_t start[] = {0x5D, 0x03, 1, 1};
  assert_int_equal(crtp_encode(&p, out, sizeof out), sizeof start);
  assert_memory_equal(out, start, sizeof start);
  const uint8_t rep[] = {0x5D, 0x06, 1, 12};
  crtp_log_reply lr;
  assert_int_equal(crtp_decode(rep, sizeof rep, &p), 0);
  assert_int_equal(crtp_log_reply_parse(&p, &lr), 0);
  assert_int_equal(lr.cmd, 6);
  assert_int_equal(lr.block, 1);
  assert_int_equal(lr.result, 12);
}

static void test_param_read(void **state) {
  (void)state;
  crtp_packet p;
  crtp_param_read_request(&p, 0x0201);
  uint8_t out[CRTP_MAX_PACKET];
  const uint8_t req[] = {0x2D, 0x01, 0x02};
  assert_int_equal(crtp_encode(&p, out, sizeof out), 3);
  assert_memory_equal(out, req, 3);
  /* reply [id u16, status, float 1.0] */
  const uint8_t rep[] = {0x2D, 0x01, 0x02, 0x00, 0x00, 0x00, 0x80, 0x3F};
  crtp_param_value pv;
  double v;
  assert_int_equal(crtp_decode(rep, sizeof rep, &p), 0);
  assert_int_equal(crtp_param_read_parse(&p, &pv), 0);
  assert_int_equal(pv.id, 0x0201);
  assert_int_equal(pv.status, 0);
  assert_int_equal(crtp_param_value_decode(CRTP_PARAM_FLOAT, pv.value, pv.value_len, &v), 4);
  assert_true(v == 1.0);
  /* read-only flag bits above the type are ignored; u16 needs 2 bytes */
  assert_int_equal(crtp_param_value_decode(0x40 | CRTP_PARAM_UINT16, pv.value, 2, &v), 2);
  assert_true(v == 0);
  assert_int_equal(crtp_param_value_decode(CRTP_PARAM_DOUBLE, pv.value, pv.value_len, &v), -1);
}

/* port 6 as crtp_localization_service.h lays it out (cflib's struct.pack '<fff' and
 * '<Bfffffff'), and a param write [id u16, value] */
static void test_localization_and_param_write(void **state) {
  (void)state;
  crtp_packet p;
  const float pos[3] = {1.0f, -2.0f, 0.5f}, quat[4] = {0.0f, 0.0f, 0.5f, 0.8660254f};
  crtp_ext_position_encode(&p, pos);
  assert_int_equal(p.port, 6);
  assert_int_equal(p.channel, 0);
  assert_int_equal(p.len, 12);
  const uint8_t pos_bytes[12] = {0, 0, 0x80, 0x3F, 0, 0, 0, 0xC0, 0, 0, 0, 0x3F};
  assert_memory_equal(p.data, pos_bytes, 12);
  crtp_ext_pose_encode(&p, pos, quat);
  assert_int_equal(p.channel, 1);
  assert_int_equal(p.len, 29);
  assert_int_equal(p.data[0], 8); /* EXT_POSE */
  assert_memory_equal(p.data + 1, pos_bytes, 12);
  float f;
  memcpy(&f, p.data + 13 + 8, 4); /* qz */
  assert_true(f == 0.5f);
  memcpy(&f, p.data + 13 + 12, 4); /* qw */
  assert_true(f == 0.8660254f);
  assert_int_equal(crtp_param_write_encode(&p, 0x0138, CRTP_PARAM_UINT8 | 0x20, 2), 0);
  const uint8_t w[3] = {0x38, 0x01, 2};
  assert_int_equal(p.port, 2);
  assert_int_equal(p.channel, 2);
  assert_int_equal(p.len, 3);
  assert_memory_equal(p.data, w, 3);
  assert_int_equal(crtp_param_write_encode(&p, 1, CRTP_PARAM_INT16, -2), 0);
  const uint8_t w16[4] = {1, 0, 0xFE, 0xFF};
  assert_memory_equal(p.data, w16, 4);
  /* what the type cannot hold is refused */
  assert_int_equal(crtp_param_write_encode(&p, 1, CRTP_PARAM_UINT8, 256), -1);
  assert_int_equal(crtp_param_write_encode(&p, 1, CRTP_PARAM_UINT8, 1.5), -1);
  assert_int_equal(crtp_param_write_encode(&p, 1, CRTP_PARAM_DOUBLE, 1), -1);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_header),
      cmocka_unit_test(test_decode_rejects),
      cmocka_unit_test(test_rpyt_layout),
      cmocka_unit_test(test_rpyt_limits),
      cmocka_unit_test(test_stop),
      cmocka_unit_test(test_crc32),
      cmocka_unit_test(test_localization_and_param_write),
      cmocka_unit_test(test_log_values),
      cmocka_unit_test(test_log_data_block),
      cmocka_unit_test(test_toc),
      cmocka_unit_test(test_log_control),
      cmocka_unit_test(test_param_read),
      cmocka_unit_test(test_high_level),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
