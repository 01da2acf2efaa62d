/* Fuzz harness: the CRTP decoders (services/crtp) on arbitrary bytes, as cfsim-crtp and
 * cfsim-fakecf meet them from the link: the packet decoder, then every parser a packet can
 * reach whatever its port (TOC info and items, log control replies, log data and the block
 * decoder with types taken from the input, param values, setpoints). Each must return without
 * reading outside the packet, and decoding is a pure function of the bytes. Built only when
 * services/crtp/crtp.h exists. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "crtp.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void parse_all(const crtp_packet *p, const uint8_t *data, size_t size) {
  crtp_toc_info info;
  crtp_toc_item item;
  crtp_log_reply reply;
  crtp_log_data d;
  crtp_param_value pv;
  crtp_rpyt sp;
  double v[CRTP_LOG_MAX_ENTRIES * 4];
  (void)crtp_toc_info_parse(p, 0, &info);
  (void)crtp_toc_info_parse(p, 1, &info);
  (void)crtp_toc_item_parse(p, &item);
  (void)crtp_log_reply_parse(p, &reply);
  if (crtp_log_data_parse(p, &d) == 0) {
    /* the block's entry types: the input's last bytes, at most as many values as fit */
    int n = (int)(size < 8 ? size : 8);
    uint8_t types[8];
    for (int i = 0; i < n; i++)
      types[i] = data[size - 1 - (size_t)i];
    (void)crtp_log_block_decode(&d, types, n, v);
  }
  if (crtp_param_read_parse(p, &pv) == 0 && pv.value_len > 0)
    (void)crtp_param_value_decode(data[0], pv.value, pv.value_len, &v[0]);
  (void)crtp_rpyt_decode(p, &sp);
  (void)crtp_is_stop(p);
  (void)crtp_is_null(p);
  for (uint8_t t = 0; t < 16; t++)
    (void)crtp_log_value_decode(t, data, size, &v[0]);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  crtp_packet a, b;
  memset(&a, 0, sizeof a);
  memset(&b, 0, sizeof b);
  int rc = crtp_decode(data, size, &a);
  if (crtp_decode(data, size, &b) != rc || memcmp(&a, &b, sizeof a) != 0) abort();
  if (rc == 0) parse_all(&a, data, size);
  return 0;
}
