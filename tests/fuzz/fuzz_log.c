/* Fuzz harness: the CBOR run-log reader on arbitrary bytes. Reads the header and every sample
 * until the end or an error, then checks what the reader reports about where it stopped. */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfs_log.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void fail(const char *what) {
  fprintf(stderr, "fuzz_log: %s\n", what);
  abort();
}

/* Strings the reader hands out must be terminated where it says (touching every byte lets
 * ASan see a bad pointer). */
static void touch(const char *s) {
  if (s == NULL) fail("NULL string in the header");
  (void)strlen(s);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  cfs_log_header h;
  char err[512] = "";
  cfs_log_reader *r = cfs_log_reader_open_memory(data, size, "fuzz.cbor", &h, err, sizeof err);
  if (r == NULL) {
    if (err[0] == '\0') fail("open failed without a message");
    return 0;
  }
  touch(h.run_id);
  touch(h.scenario);
  for (size_t i = 0; i < h.n_params; i++) {
    touch(h.params[i].key);
    touch(h.params[i].value);
  }
  for (size_t i = 0; i < h.n_participants; i++) {
    touch(h.participants[i].name);
    touch(h.participants[i].role);
  }
  for (size_t i = 0; i < h.n_topics; i++) {
    touch(h.topics[i].topic);
    touch(h.topics[i].type);
  }

  cfs_log_sample s;
  int rc;
  uint64_t n = 0;
  while ((rc = cfs_log_reader_next(r, &s, err, sizeof err)) == 1) {
    n++;
    if (s.n_fields < 0 || s.n_fields > CFS_LOG_MAX_FIELDS) fail("field count out of range");
    if (memchr(s.topic, '\0', sizeof s.topic) == NULL) fail("unterminated topic");
    if (memchr(s.writer, '\0', sizeof s.writer) == NULL) fail("unterminated writer");
    for (int i = 0; i < s.n_fields; i++) {
      const cfs_log_field *f = &s.fields[i];
      if (f->count < 0 || f->count > CFS_LOG_MAX_VALUES) fail("value count out of range");
      if (cfs_log_sample_field(&s, f->name) == NULL) fail("a field cannot be found by name");
    }
    if (cfs_log_reader_item_offset(r) >= size) fail("item offset beyond the data");
  }
  if (n != cfs_log_reader_samples(r)) fail("sample count differs from the samples returned");
  if (cfs_log_reader_valid_bytes(r) > size) fail("valid prefix longer than the data");
  cfs_log_status st = cfs_log_reader_status(r);
  if (rc == 0) {
    if (st != CFS_LOG_COMPLETE || cfs_log_reader_trailer(r) == NULL) fail("end without trailer");
    if (cfs_log_reader_valid_bytes(r) != size) fail("complete log shorter than the data");
  } else {
    if (err[0] == '\0') fail("read failed without a message");
    if (st != CFS_LOG_CUT_SHORT && st != CFS_LOG_CORRUPT) fail("failure with a reading status");
    /* after an error, the same answer again */
    char again[512] = "";
    if (cfs_log_reader_next(r, &s, again, sizeof again) != -1 || strcmp(err, again) != 0)
      fail("a second call after an error answers differently");
  }
  cfs_log_reader_close(r);
  return 0;
}
