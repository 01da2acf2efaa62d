/* Fuzz harness: the CRTP packet decoder (services/crtp) on arbitrary bytes. Built only when
 * services/crtp/crtp.h exists. The decoder must return without reading outside buf, whatever
 * the bytes, and a second decode of the same bytes must give the same answer. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "crtp.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  crtp_packet out;
  memset(&out, 0, sizeof out);
  int rc = crtp_decode(data, size, &out);
  memset(&out, 0, sizeof out);
  /* decoding is a pure function of the bytes (no state kept between calls) */
  if (crtp_decode(data, size, &out) != rc) abort();
  return 0;
}
