/* Writes one valid datagram of every gateway wire message type into a directory, encoded with
 * gw_wire_encode: the seed corpus of fuzz_wire (tests/fuzz/wire/seeds). */
#include <stdio.h>
#include <string.h>

#include "gw_wire.h"

static int write_seed(const char *dir, const char *name, const gw_wire_msg *m) {
  static uint8_t buf[GW_WIRE_MAX_DATAGRAM];
  size_t len;
  char why[256];
  if (gw_wire_encode(m, buf, sizeof buf, &len, why, sizeof why) != GW_WIRE_OK) {
    fprintf(stderr, "gen_wire_seeds: %s: %s\n", name, why);
    return -1;
  }
  char path[1024];
  snprintf(path, sizeof path, "%s/%s.cbor", dir, name);
  FILE *f = fopen(path, "wb");
  if (f == NULL || fwrite(buf, 1, len, f) != len || fclose(f) != 0) {
    fprintf(stderr, "gen_wire_seeds: %s: cannot write\n", path);
    return -1;
  }
  return 0;
}

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: gen_wire_seeds DIR\n");
    return 2;
  }
  const char *dir = argv[1];
  static gw_wire_msg m;
  int rc = 0;

  memset(&m, 0, sizeof m);
  m.type = GW_MSG_HELLO;
  m.session = 0x1234abcd;
  snprintf(m.role, sizeof m.role, "controller");
  m.vehicles = 2;
  m.realtime = 0;
  m.n_tasks = 1;
  snprintf(m.tasks[0].name, sizeof m.tasks[0].name, "control");
  m.tasks[0].rate_hz = 500;
  m.tasks[0].n_in = 2;
  snprintf(m.tasks[0].in[0], GW_WIRE_NAME_LEN, "State");
  snprintf(m.tasks[0].in[1], GW_WIRE_NAME_LEN, "Setpoint");
  m.tasks[0].n_out = 1;
  snprintf(m.tasks[0].out[0], GW_WIRE_NAME_LEN, "Motors");
  m.n_params = 2;
  snprintf(m.params[0].key, GW_WIRE_KEY_LEN, "controller.kp_xy");
  snprintf(m.params[0].value, GW_WIRE_VALUE_LEN, "0.4");
  snprintf(m.params[1].key, GW_WIRE_KEY_LEN, "run.seed");
  snprintf(m.params[1].value, GW_WIRE_VALUE_LEN, "7");
  rc |= write_seed(dir, "hello", &m);
  m.realtime = 1.5;
  rc |= write_seed(dir, "hello-realtime", &m);

  memset(&m, 0, sizeof m);
  m.type = GW_MSG_WELCOME;
  m.session = 0x1234abcd;
  snprintf(m.text, sizeof m.text, "cfsim-device controller");
  rc |= write_seed(dir, "welcome", &m);

  /* step: two ports (state of 3 values, one null), two vehicles */
  static const double values[] = {0.1, -2.5, 3e8, 1.0, 0.0, -0.0};
  memset(&m, 0, sizeof m);
  m.type = GW_MSG_STEP;
  m.session = 0x1234abcd;
  m.seq = 42;
  m.task = 0;
  m.tick = 1200;
  m.index = 500;
  m.ports.n = 2;
  m.ports.n_vehicles = 2;
  m.ports.present[0] = 1;
  m.ports.n_values[0] = 3;
  m.ports.values[0] = values;
  rc |= write_seed(dir, "step", &m);
  m.initial = 1;
  m.tick = 0;
  m.index = 0;
  rc |= write_seed(dir, "step-initial", &m);

  m.initial = 0;
  m.type = GW_MSG_INPUT;
  m.tick = 2400;
  m.index = 1000;
  rc |= write_seed(dir, "input", &m);

  m.type = GW_MSG_ANSWER;
  m.ports.n = 1;
  m.ports.n_values[0] = 2;
  rc |= write_seed(dir, "answer", &m);
  m.time_us = 123456;
  rc |= write_seed(dir, "answer-realtime", &m);

  memset(&m, 0, sizeof m);
  m.type = GW_MSG_NAK;
  m.session = 0x1234abcd;
  m.seq = 7;
  snprintf(m.text, sizeof m.text, "truncated datagram");
  rc |= write_seed(dir, "nak", &m);

  m.type = GW_MSG_ERROR;
  snprintf(m.text, sizeof m.text, "unknown task 3");
  rc |= write_seed(dir, "error-seq", &m);
  m.seq = 0;
  rc |= write_seed(dir, "error", &m);

  memset(&m, 0, sizeof m);
  m.type = GW_MSG_BYE;
  m.session = 0x1234abcd;
  rc |= write_seed(dir, "bye", &m);
  return rc == 0 ? 0 : 1;
}
