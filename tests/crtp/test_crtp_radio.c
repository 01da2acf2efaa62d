/* The Crazyradio link (services/crtp/crtp_radio.c) against a scripted USB fake: the URI, the
 * radio set-up the dongle is sent, a packet out on the bulk endpoint, the downlink packets that
 * ride on acknowledgements (queued, polled with the null packet when the host has nothing to
 * send), a missing acknowledgement, and refusals. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "crtp_radio.h"

typedef struct {
  int opened, closed, fail_open;
  int n_control;
  uint8_t request[16];
  uint16_t value[16];
  uint8_t data[16][5];
  int n_out;
  uint8_t out[16][32];
  int out_len[16];
  /* answers to the next bulk IN transfers */
  int n_answers, next_answer;
  uint8_t answer[16][33];
  int answer_len[16];
} fake_usb;

static fake_usb F;

static void *fake_open(void *ctx, int index, char *err, size_t errlen) {
  (void)ctx;
  if (F.fail_open) {
    snprintf(err, errlen, "no Crazyradio %d", index);
    return NULL;
  }
  F.opened++;
  return &F;
}
static int fake_control(void *dev, uint8_t request, uint16_t value, const uint8_t *data,
                        uint16_t len) {
  assert_ptr_equal(dev, &F);
  F.request[F.n_control] = request;
  F.value[F.n_control] = value;
  if (data) memcpy(F.data[F.n_control], data, len < 5 ? len : 5);
  F.n_control++;
  return 0;
}
static int fake_bulk(void *dev, uint8_t endpoint, uint8_t *data, int len, unsigned timeout_ms) {
  (void)dev, (void)timeout_ms;
  if (endpoint == CRTP_RADIO_EP_OUT) {
    memcpy(F.out[F.n_out], data, (size_t)len);
    F.out_len[F.n_out++] = len;
    return len;
  }
  assert_int_equal(endpoint, CRTP_RADIO_EP_IN);
  if (F.next_answer >= F.n_answers) { /* acknowledged, nothing on it */
    data[0] = 0x01;
    return 1;
  }
  int k = F.next_answer++;
  memcpy(data, F.answer[k], (size_t)F.answer_len[k]);
  return F.answer_len[k];
}
static void fake_close(void *dev) {
  assert_ptr_equal(dev, &F);
  F.closed++;
}
static const crtp_usb_ops FAKE = {fake_open, fake_control, fake_bulk, fake_close, NULL};

static int reset_fake(void **state) {
  (void)state;
  memset(&F, 0, sizeof F);
  return 0;
}

static void test_parse(void **state) {
  (void)state;
  crtp_radio_uri u;
  char err[256];
  assert_int_equal(crtp_radio_parse("radio://0/80/2M/E7E7E7E701", &u, err, sizeof err), 0);
  assert_int_equal(u.index, 0);
  assert_int_equal(u.channel, 80);
  assert_int_equal(u.rate, 2);
  const uint8_t want[5] = {0xE7, 0xE7, 0xE7, 0xE7, 0x01};
  assert_memory_equal(u.address, want, 5);
  assert_int_equal(crtp_radio_parse("radio://1/10/250K", &u, err, sizeof err), 0);
  assert_int_equal(u.rate, 0);
  const uint8_t dflt[5] = {0xE7, 0xE7, 0xE7, 0xE7, 0xE7};
  assert_memory_equal(u.address, dflt, 5); /* the default address */
  assert_int_equal(crtp_radio_parse("radio://0/126/2M", &u, err, sizeof err), -1);
  assert_non_null(strstr(err, "channel 0..125"));
  assert_int_equal(crtp_radio_parse("radio://0/80/3M", &u, err, sizeof err), -1);
  assert_non_null(strstr(err, "data rate '3M'"));
  assert_int_equal(crtp_radio_parse("radio://0/80/2M/E7E7", &u, err, sizeof err), -1);
  assert_non_null(strstr(err, "10 hex digits"));
  assert_int_equal(crtp_radio_parse("radio://0/80/2M/E7E7E7E7ZZ", &u, err, sizeof err), -1);
  assert_int_equal(crtp_radio_parse("radio://x", &u, err, sizeof err), -1);
}

static void test_setup_and_send(void **state) {
  (void)state;
  crtp_link l;
  char err[256];
  memset(&l, 0, sizeof l);
  assert_int_equal(crtp_radio_open("radio://0/80/2M/E7E7E7E7E7", &FAKE, &l, err, sizeof err), 0);
  assert_int_equal(F.opened, 1);
  /* data rate 2M, channel 80, the address, acks on, 3 retransmissions, full power */
  assert_int_equal(F.n_control, 7);
  assert_int_equal(F.request[0], CRTP_RADIO_SET_DATA_RATE);
  assert_int_equal(F.value[0], 2);
  assert_int_equal(F.request[1], CRTP_RADIO_SET_CHANNEL);
  assert_int_equal(F.value[1], 80);
  assert_int_equal(F.request[2], CRTP_RADIO_SET_ADDRESS);
  const uint8_t addr[5] = {0xE7, 0xE7, 0xE7, 0xE7, 0xE7};
  assert_memory_equal(F.data[2], addr, 5);
  assert_int_equal(F.request[3], CRTP_RADIO_ACK_ENABLE);
  assert_int_equal(F.value[3], 1);
  assert_int_equal(F.request[4], CRTP_RADIO_SET_ARC);
  assert_int_equal(F.value[4], 3);

  /* a setpoint goes out as one bulk transfer: header byte, payload */
  crtp_packet p;
  const uint8_t payload[3] = {1, 2, 3};
  crtp_packet_init(&p, 3, 0, payload, sizeof payload);
  assert_int_equal(l.send(&l, &p), 0);
  assert_int_equal(F.n_out, 1);
  assert_int_equal(F.out_len[0], 4);
  assert_int_equal(F.out[0][0], crtp_header(3, 0));
  assert_memory_equal(F.out[0] + 1, payload, 3);
  l.close(&l);
  assert_int_equal(F.closed, 1);
}

static void test_downlink_on_acks(void **state) {
  (void)state;
  crtp_link l;
  char err[256];
  memset(&l, 0, sizeof l);
  assert_int_equal(crtp_radio_open("radio://0/80/2M", &FAKE, &l, err, sizeof err), 0);
  /* the ack of the first poll carries a log data packet (port 5 channel 2) */
  F.answer[0][0] = 0x01;
  F.answer[0][1] = crtp_header(5, 2);
  F.answer[0][2] = 7;
  F.answer_len[0] = 3;
  /* then an answer without acknowledgement (lost), then the ack carries the null packet */
  F.answer[1][0] = 0x30;
  F.answer_len[1] = 1;
  F.answer[2][0] = 0x01;
  F.answer[2][1] = 0xFF;
  F.answer_len[2] = 2;
  F.n_answers = 3;
  crtp_packet p;
  assert_int_equal(l.recv(&l, &p, 0.5), 1);
  assert_int_equal(p.port, 5);
  assert_int_equal(p.channel, 2);
  assert_int_equal(p.len, 1);
  assert_int_equal(p.data[0], 7);
  assert_int_equal(F.n_out, 1);
  assert_int_equal(F.out_len[0], 1);
  assert_int_equal(F.out[0][0], 0xFF); /* it polled with the null packet */
  /* nothing more comes: the lost answer and the null packet are no packets; timeout */
  assert_int_equal(l.recv(&l, &p, 0.01), 0);
  assert_true(F.n_out >= 3);
  l.close(&l);
}

static void test_refusals(void **state) {
  (void)state;
  crtp_link l;
  char err[256];
  memset(&l, 0, sizeof l);
  F.fail_open = 1;
  assert_int_equal(crtp_radio_open("radio://2/80/2M", &FAKE, &l, err, sizeof err), -1);
  assert_non_null(strstr(err, "no Crazyradio 2"));
  assert_int_equal(crtp_radio_open("radio://0/80/2M", NULL, &l, err, sizeof err), -1);
  assert_non_null(strstr(err, "no libusb"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup(test_parse, reset_fake),
      cmocka_unit_test_setup(test_setup_and_send, reset_fake),
      cmocka_unit_test_setup(test_downlink_on_acks, reset_fake),
      cmocka_unit_test_setup(test_refusals, reset_fake),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
