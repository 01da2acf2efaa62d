/* cfs_mcap: MCAP writer (see cfs_mcap.h). Integers are little-endian; strings and byte arrays
 * carry a uint32 length (chunk records a uint64 one). */
#include "cfs_mcap.h"

#include <errno.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zstd.h>

#define MCAP_MAGIC "\x89MCAP0\r\n"
#define MCAP_MAGIC_LEN 8
#define MCAP_ZSTD_LEVEL 3 /* zstd's default: most of the gain at a fraction of the time */

enum {
  OP_HEADER = 0x01,
  OP_FOOTER = 0x02,
  OP_SCHEMA = 0x03,
  OP_CHANNEL = 0x04,
  OP_MESSAGE = 0x05,
  OP_CHUNK = 0x06,
  OP_MESSAGE_INDEX = 0x07,
  OP_CHUNK_INDEX = 0x08,
  OP_STATISTICS = 0x0b,
  OP_SUMMARY_OFFSET = 0x0e,
  OP_DATA_END = 0x0f
};

/* ---- CRC32 (IEEE 802.3, reflected), as MCAP uses ---- */

static uint32_t crc_table[256];

static void crc_init(void) {
  for (uint32_t i = 0; i < 256; i++) {
    uint32_t c = i;
    for (int k = 0; k < 8; k++)
      c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
    crc_table[i] = c;
  }
}

/* Running CRC: start with 0, feed the bytes, the result is the CRC of all of them. */
static uint32_t crc_update(uint32_t crc, const void *data, size_t n) {
  const unsigned char *p = data;
  crc = ~crc;
  for (size_t i = 0; i < n; i++)
    crc = crc_table[(crc ^ p[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

/* ---- a growable byte buffer ---- */

typedef struct {
  unsigned char *p;
  size_t n, cap;
  bool oom;
} mcap_buf;

static void buf_put(mcap_buf *b, const void *data, size_t n) {
  if (b->oom) return;
  if (b->n + n > b->cap) {
    size_t cap = b->cap > 0 ? b->cap : 4096;
    while (cap < b->n + n)
      cap *= 2;
    unsigned char *p = realloc(b->p, cap);
    if (p == NULL) {
      b->oom = true;
      return;
    }
    b->p = p;
    b->cap = cap;
  }
  if (n > 0) memcpy(b->p + b->n, data, n);
  b->n += n;
}

static void buf_u8(mcap_buf *b, uint8_t v) {
  buf_put(b, &v, 1);
}

static void buf_le(mcap_buf *b, uint64_t v, int bytes) {
  unsigned char le[8];
  for (int i = 0; i < bytes; i++)
    le[i] = (unsigned char)(v >> (8 * i));
  buf_put(b, le, (size_t)bytes);
}

static void buf_u16(mcap_buf *b, uint16_t v) {
  buf_le(b, v, 2);
}
static void buf_u32(mcap_buf *b, uint32_t v) {
  buf_le(b, v, 4);
}
static void buf_u64(mcap_buf *b, uint64_t v) {
  buf_le(b, v, 8);
}

static void buf_str(mcap_buf *b, const char *s) {
  size_t n = strlen(s);
  buf_u32(b, (uint32_t)n);
  buf_put(b, s, n);
}

/* Overwrites 8 bytes at `at` (a length reserved earlier). */
static void buf_patch_u64(mcap_buf *b, size_t at, uint64_t v) {
  if (b->oom) return;
  for (int i = 0; i < 8; i++)
    b->p[at + (size_t)i] = (unsigned char)(v >> (8 * i));
}

/* Starts a record: opcode and a length to patch with record_end. */
static size_t record_begin(mcap_buf *b, uint8_t op) {
  buf_u8(b, op);
  size_t at = b->n;
  buf_u64(b, 0);
  return at;
}

static void record_end(mcap_buf *b, size_t at) {
  buf_patch_u64(b, at, b->n - at - 8);
}

/* ---- the writer ---- */

typedef struct {
  uint64_t *pairs; /* log_time, offset, log_time, offset, ... */
  size_t n, cap;
} message_index;

typedef struct {
  uint64_t start_time, end_time, chunk_offset, chunk_length, index_length;
  uint64_t compressed, uncompressed;
  int n_offsets;
  uint16_t channel[CFS_MCAP_MAX_CHANNELS];
  uint64_t offset[CFS_MCAP_MAX_CHANNELS];
} chunk_entry;

struct cfs_mcap_writer {
  FILE *file;
  char *path;
  uint64_t offset;   /* bytes written to the file */
  uint32_t data_crc; /* of everything written so far (the data section, until Data End) */
  mcap_buf rec;      /* records being assembled before they go to the file */
  mcap_buf schemas;  /* every Schema record, again for the summary */
  mcap_buf channels; /* every Channel record, again for the summary */
  int n_schemas, n_channels;
  /* the open chunk */
  mcap_buf chunk;
  uint64_t chunk_start, chunk_end;
  uint64_t chunk_messages;
  message_index index[CFS_MCAP_MAX_CHANNELS];
  /* the file so far */
  chunk_entry *chunks;
  size_t n_chunks, cap_chunks;
  uint64_t messages, start_time, end_time;
  uint64_t channel_count[CFS_MCAP_MAX_CHANNELS];
  void *zbuf;
  size_t zcap;
  bool failed;
  char err[512];
};

static int fail(cfs_mcap_writer *w, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int fail(cfs_mcap_writer *w, const char *fmt, ...) {
  if (w->failed) return -1;
  char detail[400];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(detail, sizeof detail, fmt, ap);
  va_end(ap);
  snprintf(w->err, sizeof w->err, "%s: %s", w->path, detail);
  w->failed = true;
  return -1;
}

/* Writes bytes to the file, keeping the offset and the running CRC. */
static int emit(cfs_mcap_writer *w, const void *data, size_t n) {
  if (w->failed) return -1;
  if (n > 0 && fwrite(data, 1, n, w->file) != n)
    return fail(w, "write failed at byte %llu: %s", (unsigned long long)w->offset, strerror(errno));
  w->data_crc = crc_update(w->data_crc, data, n);
  w->offset += n;
  return 0;
}

/* Writes the assembled records (w->rec) and empties it. */
static int emit_rec(cfs_mcap_writer *w) {
  if (w->rec.oom) return fail(w, "out of memory");
  int rc = emit(w, w->rec.p, w->rec.n);
  w->rec.n = 0;
  return rc;
}

cfs_mcap_writer *cfs_mcap_open(const char *path, const char *library, char *err, size_t errlen) {
  crc_init();
  cfs_mcap_writer *w = calloc(1, sizeof *w);
  if (w == NULL || (w->path = strdup(path)) == NULL) {
    snprintf(err, errlen, "%s: out of memory", path);
    free(w);
    return NULL;
  }
  w->file = fopen(path, "wb");
  if (w->file == NULL) {
    snprintf(err, errlen, "%s: cannot create: %s", path, strerror(errno));
    free(w->path);
    free(w);
    return NULL;
  }
  emit(w, MCAP_MAGIC, MCAP_MAGIC_LEN);
  size_t at = record_begin(&w->rec, OP_HEADER);
  buf_str(&w->rec, ""); /* profile: none of the well-known ones (ros1, ros2) */
  buf_str(&w->rec, library);
  record_end(&w->rec, at);
  if (emit_rec(w) != 0) {
    snprintf(err, errlen, "%s", w->err);
    cfs_mcap_abandon(w);
    return NULL;
  }
  return w;
}

const char *cfs_mcap_error(const cfs_mcap_writer *w) {
  return w->err;
}

static int flush_chunk(cfs_mcap_writer *w);

int cfs_mcap_add_schema(cfs_mcap_writer *w, const char *name, const char *encoding,
                        const void *data, size_t size) {
  if (w->failed) return -1;
  if (w->n_schemas == CFS_MCAP_MAX_SCHEMAS)
    return fail(w, "more than %d schemas", CFS_MCAP_MAX_SCHEMAS);
  if (flush_chunk(w) != 0) return -1; /* a schema is defined before the messages that use it */
  int id = ++w->n_schemas;
  size_t start = w->rec.n, at = record_begin(&w->rec, OP_SCHEMA);
  buf_u16(&w->rec, (uint16_t)id);
  buf_str(&w->rec, name);
  buf_str(&w->rec, encoding);
  buf_u32(&w->rec, (uint32_t)size);
  buf_put(&w->rec, data, size);
  record_end(&w->rec, at);
  if (!w->rec.oom) buf_put(&w->schemas, w->rec.p + start, w->rec.n - start);
  return emit_rec(w) == 0 ? id : -1;
}

int cfs_mcap_add_channel(cfs_mcap_writer *w, int schema_id, const char *topic,
                         const char *message_encoding) {
  if (w->failed) return -1;
  if (w->n_channels == CFS_MCAP_MAX_CHANNELS)
    return fail(w, "more than %d channels", CFS_MCAP_MAX_CHANNELS);
  if (schema_id < 0 || schema_id > w->n_schemas)
    return fail(w, "channel %s: no schema %d", topic, schema_id);
  if (flush_chunk(w) != 0) return -1;
  int id = w->n_channels++;
  size_t start = w->rec.n, at = record_begin(&w->rec, OP_CHANNEL);
  buf_u16(&w->rec, (uint16_t)id);
  buf_u16(&w->rec, (uint16_t)schema_id);
  buf_str(&w->rec, topic);
  buf_str(&w->rec, message_encoding);
  buf_u32(&w->rec, 0); /* metadata: an empty map */
  record_end(&w->rec, at);
  if (!w->rec.oom) buf_put(&w->channels, w->rec.p + start, w->rec.n - start);
  return emit_rec(w) == 0 ? id : -1;
}

int cfs_mcap_write(cfs_mcap_writer *w, int channel_id, uint32_t sequence, uint64_t log_time_ns,
                   const void *data, size_t size) {
  if (w->failed) return -1;
  if (channel_id < 0 || channel_id >= w->n_channels)
    return fail(w, "message on unknown channel %d", channel_id);
  message_index *ix = &w->index[channel_id];
  if (ix->n + 2 > ix->cap) {
    size_t cap = ix->cap > 0 ? ix->cap * 2 : 256;
    uint64_t *p = realloc(ix->pairs, cap * sizeof *p);
    if (p == NULL) return fail(w, "out of memory");
    ix->pairs = p;
    ix->cap = cap;
  }
  ix->pairs[ix->n++] = log_time_ns;
  ix->pairs[ix->n++] = w->chunk.n; /* offset in the uncompressed chunk records */
  size_t at = record_begin(&w->chunk, OP_MESSAGE);
  buf_u16(&w->chunk, (uint16_t)channel_id);
  buf_u32(&w->chunk, sequence);
  buf_u64(&w->chunk, log_time_ns);
  buf_u64(&w->chunk, log_time_ns); /* publish time: the same, a simulation has one clock */
  buf_put(&w->chunk, data, size);
  record_end(&w->chunk, at);
  if (w->chunk.oom) return fail(w, "out of memory");
  if (w->chunk_messages == 0 || log_time_ns < w->chunk_start) w->chunk_start = log_time_ns;
  if (w->chunk_messages == 0 || log_time_ns > w->chunk_end) w->chunk_end = log_time_ns;
  if (w->messages == 0 || log_time_ns < w->start_time) w->start_time = log_time_ns;
  if (w->messages == 0 || log_time_ns > w->end_time) w->end_time = log_time_ns;
  w->chunk_messages++;
  w->messages++;
  w->channel_count[channel_id]++;
  return w->chunk.n >= CFS_MCAP_CHUNK_BYTES ? flush_chunk(w) : 0;
}

/* Compresses and writes the open chunk and its message indexes; notes its chunk index. */
static int flush_chunk(cfs_mcap_writer *w) {
  if (w->failed) return -1;
  if (w->chunk_messages == 0) return 0;
  size_t bound = ZSTD_compressBound(w->chunk.n);
  if (bound > w->zcap) {
    void *z = realloc(w->zbuf, bound);
    if (z == NULL) return fail(w, "out of memory");
    w->zbuf = z;
    w->zcap = bound;
  }
  size_t zn = ZSTD_compress(w->zbuf, w->zcap, w->chunk.p, w->chunk.n, MCAP_ZSTD_LEVEL);
  if (ZSTD_isError(zn)) return fail(w, "zstd: %s", ZSTD_getErrorName(zn));
  if (w->n_chunks == w->cap_chunks) {
    size_t cap = w->cap_chunks > 0 ? w->cap_chunks * 2 : 16;
    chunk_entry *c = realloc(w->chunks, cap * sizeof *c);
    if (c == NULL) return fail(w, "out of memory");
    w->chunks = c;
    w->cap_chunks = cap;
  }
  chunk_entry *ce = &w->chunks[w->n_chunks++];
  memset(ce, 0, sizeof *ce);
  ce->start_time = w->chunk_start;
  ce->end_time = w->chunk_end;
  ce->chunk_offset = w->offset;
  ce->compressed = zn;
  ce->uncompressed = w->chunk.n;

  size_t at = record_begin(&w->rec, OP_CHUNK);
  buf_u64(&w->rec, w->chunk_start);
  buf_u64(&w->rec, w->chunk_end);
  buf_u64(&w->rec, w->chunk.n);
  buf_u32(&w->rec, crc_update(0, w->chunk.p, w->chunk.n));
  buf_str(&w->rec, "zstd");
  buf_u64(&w->rec, zn);
  buf_put(&w->rec, w->zbuf, zn);
  record_end(&w->rec, at);
  ce->chunk_length = w->rec.n;
  if (emit_rec(w) != 0) return -1;

  uint64_t index_start = w->offset;
  for (int c = 0; c < w->n_channels; c++) {
    message_index *ix = &w->index[c];
    if (ix->n == 0) continue;
    ce->channel[ce->n_offsets] = (uint16_t)c;
    ce->offset[ce->n_offsets++] = w->offset + w->rec.n;
    size_t rat = record_begin(&w->rec, OP_MESSAGE_INDEX);
    buf_u16(&w->rec, (uint16_t)c);
    buf_u32(&w->rec, (uint32_t)(ix->n * sizeof(uint64_t)));
    for (size_t i = 0; i < ix->n; i++)
      buf_u64(&w->rec, ix->pairs[i]);
    record_end(&w->rec, rat);
    ix->n = 0;
  }
  if (emit_rec(w) != 0) return -1;
  ce->index_length = w->offset - index_start;
  w->chunk.n = 0;
  w->chunk_messages = 0;
  return 0;
}

static void free_writer(cfs_mcap_writer *w) {
  for (int c = 0; c < CFS_MCAP_MAX_CHANNELS; c++)
    free(w->index[c].pairs);
  free(w->rec.p);
  free(w->schemas.p);
  free(w->channels.p);
  free(w->chunk.p);
  free(w->chunks);
  free(w->zbuf);
  free(w->path);
  free(w);
}

void cfs_mcap_abandon(cfs_mcap_writer *w) {
  if (w == NULL) return;
  if (w->file != NULL) fclose(w->file);
  remove(w->path);
  free_writer(w);
}

typedef struct {
  uint8_t op;
  uint64_t start, length;
} summary_group;

/* The summary section, the summary offsets and the footer, assembled in w->rec. */
static void build_summary(cfs_mcap_writer *w, uint64_t summary_start) {
  mcap_buf *b = &w->rec;
  summary_group groups[4];
  int n_groups = 0;
  uint64_t at_file = summary_start;

  groups[n_groups] = (summary_group){OP_SCHEMA, at_file, w->schemas.n};
  buf_put(b, w->schemas.p, w->schemas.n);
  at_file += w->schemas.n;
  if (w->schemas.n > 0) n_groups++;
  groups[n_groups] = (summary_group){OP_CHANNEL, at_file, w->channels.n};
  buf_put(b, w->channels.p, w->channels.n);
  at_file += w->channels.n;
  if (w->channels.n > 0) n_groups++;

  size_t before = b->n;
  size_t at = record_begin(b, OP_STATISTICS);
  buf_u64(b, w->messages);
  buf_u16(b, (uint16_t)w->n_schemas);
  buf_u32(b, (uint32_t)w->n_channels);
  buf_u32(b, 0); /* attachments */
  buf_u32(b, 0); /* metadata */
  buf_u32(b, (uint32_t)w->n_chunks);
  buf_u64(b, w->messages > 0 ? w->start_time : 0);
  buf_u64(b, w->messages > 0 ? w->end_time : 0);
  buf_u32(b, (uint32_t)(w->n_channels * (2 + 8)));
  for (int c = 0; c < w->n_channels; c++) {
    buf_u16(b, (uint16_t)c);
    buf_u64(b, w->channel_count[c]);
  }
  record_end(b, at);
  groups[n_groups++] = (summary_group){OP_STATISTICS, at_file, b->n - before};
  at_file += b->n - before;

  before = b->n;
  for (size_t i = 0; i < w->n_chunks; i++) {
    const chunk_entry *ce = &w->chunks[i];
    at = record_begin(b, OP_CHUNK_INDEX);
    buf_u64(b, ce->start_time);
    buf_u64(b, ce->end_time);
    buf_u64(b, ce->chunk_offset);
    buf_u64(b, ce->chunk_length);
    buf_u32(b, (uint32_t)(ce->n_offsets * (2 + 8)));
    for (int k = 0; k < ce->n_offsets; k++) {
      buf_u16(b, ce->channel[k]);
      buf_u64(b, ce->offset[k]);
    }
    buf_u64(b, ce->index_length);
    buf_str(b, "zstd");
    buf_u64(b, ce->compressed);
    buf_u64(b, ce->uncompressed);
    record_end(b, at);
  }
  if (b->n > before) groups[n_groups++] = (summary_group){OP_CHUNK_INDEX, at_file, b->n - before};
  at_file += b->n - before;

  uint64_t offsets_start = at_file;
  for (int g = 0; g < n_groups; g++) {
    at = record_begin(b, OP_SUMMARY_OFFSET);
    buf_u8(b, groups[g].op);
    buf_u64(b, groups[g].start);
    buf_u64(b, groups[g].length);
    record_end(b, at);
  }
  /* the footer: its CRC covers the summary through summary_offset_start */
  buf_u8(b, OP_FOOTER);
  buf_u64(b, 8 + 8 + 4); /* the length goes into the CRC, so it is written first */
  buf_u64(b, summary_start);
  buf_u64(b, offsets_start);
  if (!b->oom) buf_u32(b, crc_update(0, b->p, b->n));
  buf_put(b, MCAP_MAGIC, MCAP_MAGIC_LEN);
}

int cfs_mcap_close(cfs_mcap_writer *w, char *err, size_t errlen) {
  flush_chunk(w);
  if (!w->failed) {
    size_t at = record_begin(&w->rec, OP_DATA_END);
    buf_u32(&w->rec, w->data_crc); /* CRC of the data section, every byte before Data End */
    record_end(&w->rec, at);
    emit_rec(w);
  }
  if (!w->failed) {
    build_summary(w, w->offset);
    emit_rec(w);
  }
  if (!w->failed && fflush(w->file) != 0) fail(w, "flush failed: %s", strerror(errno));
  int close_rc = fclose(w->file);
  w->file = NULL;
  if (close_rc != 0) fail(w, "close failed: %s", strerror(errno));
  if (w->failed) {
    snprintf(err, errlen, "%s", w->err);
    remove(w->path);
    free_writer(w);
    return -1;
  }
  free_writer(w);
  return 0;
}
