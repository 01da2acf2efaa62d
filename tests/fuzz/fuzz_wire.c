/* Fuzz harness: the gateway wire decoder on arbitrary datagrams. A datagram that decodes is
 * encoded again; the encoding must decode, and encoding that once more must give the same
 * bytes (decode and encode agree on what a message is). */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gw_wire.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define STORE_CAP 4096

/* decoded messages are large (the parameter list): static, so they are not on the stack */
static gw_wire_msg msg, again;
static double store[STORE_CAP], store_again[STORE_CAP];
static uint8_t first[GW_WIRE_MAX_DATAGRAM], second[GW_WIRE_MAX_DATAGRAM];

static void fail(const char *what, const char *why) {
  fprintf(stderr, "fuzz_wire: %s: %s\n", what, why);
  abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  char why[256] = "";
  gw_wire_status st = gw_wire_decode(&msg, data, size, store, STORE_CAP, why, sizeof why);
  if (st != GW_WIRE_OK) {
    if (why[0] == '\0') fail("rejected without a reason", "");
    if (st != GW_WIRE_MALFORMED && st != GW_WIRE_VERSION_MISMATCH) fail("unknown status", why);
    return 0;
  }
  (void)gw_wire_type_name(msg.type);

  size_t len1, len2;
  why[0] = '\0';
  if (gw_wire_encode(&msg, first, sizeof first, &len1, why, sizeof why) != GW_WIRE_OK) {
    /* every element is re-encoded in at most 9 bytes per input byte (an integer as a float64) */
    if (size * 9 < GW_WIRE_MAX_DATAGRAM) fail("a decoded message does not encode", why);
    return 0;
  }
  if (gw_wire_decode(&again, first, len1, store_again, STORE_CAP, why, sizeof why) != GW_WIRE_OK)
    fail("an encoded message does not decode", why);
  if (again.type != msg.type || again.session != msg.session)
    fail("type or session changed in a round trip", gw_wire_type_name(again.type));
  if (gw_wire_encode(&again, second, sizeof second, &len2, why, sizeof why) != GW_WIRE_OK)
    fail("a round-tripped message does not encode", why);
  if (len1 != len2 || memcmp(first, second, len1) != 0)
    fail("encoding is not stable across a round trip", gw_wire_type_name(msg.type));
  return 0;
}
