/* cfs_cbor: the CBOR encoder and decoder shared by the run log and the gateway's wire format.
 * Writing goes into a caller's buffer (inline heads, float64 and text; libcbor for the rest).
 * `full` is set, and nothing more is written, once an item does not fit: the caller grows the
 * buffer and retries, or reports the message too large. */
#ifndef CFS_CBOR_H
#define CFS_CBOR_H

#include <cbor.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

typedef struct {
  unsigned char *buf;
  size_t cap, len;
  bool full;
} cfs_cbor_enc;

static inline void cfs_cbor_advance(cfs_cbor_enc *e, size_t written) {
  if (written == 0)
    e->full = true;
  else
    e->len += written;
}

/* Bytes of the head of an item whose argument is v (RFC 8949 section 3: the shortest form). */
static inline size_t cfs_cbor_head_size(uint64_t v) {
  return v < 24 ? 1 : v <= 0xff ? 2 : v <= 0xffff ? 3 : v <= 0xffffffffu ? 5 : 9;
}

/* Writes the head (major type, argument v in the shortest form, as libcbor's encoders write it)
 * at p, which has room for cfs_cbor_head_size(v) bytes; returns that size. Unchecked: for a
 * writer that has checked the room of a whole item at once (the log's samples). */
static inline size_t cfs_cbor_put_head(unsigned char *p, unsigned major, uint64_t v) {
  unsigned char m = (unsigned char)(major << 5);
  if (v < 24) {
    p[0] = (unsigned char)(m | v);
    return 1;
  }
  if (v <= 0xff) {
    p[0] = (unsigned char)(m | 24);
    p[1] = (unsigned char)v;
    return 2;
  }
  if (v <= 0xffff) {
    p[0] = (unsigned char)(m | 25);
    p[1] = (unsigned char)(v >> 8);
    p[2] = (unsigned char)v;
    return 3;
  }
  int bytes = v <= 0xffffffffu ? 4 : 8;
  p[0] = (unsigned char)(m | (bytes == 4 ? 26 : 27));
  for (int i = 0; i < bytes; i++)
    p[1 + i] = (unsigned char)(v >> (8 * (bytes - 1 - i)));
  return 1 + (size_t)bytes;
}

/* A signed integer's major type (0, or 1 for a negative) and argument: CBOR negative integers
 * store -1 - v, which, computed this way, cannot overflow. */
static inline unsigned cfs_cbor_int_major(int64_t v) {
  return v >= 0 ? 0 : 1;
}
static inline uint64_t cfs_cbor_int_arg(int64_t v) {
  return v >= 0 ? (uint64_t)v : (uint64_t)(-(v + 1));
}

/* The head of an item, checked against the room left; inline because the log writes several
 * per item. */
static inline void cfs_cbor_head(cfs_cbor_enc *e, unsigned major, uint64_t v) {
  if (e->full) return;
  if (e->cap - e->len < cfs_cbor_head_size(v)) {
    e->full = true;
    return;
  }
  e->len += cfs_cbor_put_head(e->buf + e->len, major, v);
}

static inline void cfs_cbor_uint(cfs_cbor_enc *e, uint64_t v) {
  cfs_cbor_head(e, 0, v);
}

static inline void cfs_cbor_int(cfs_cbor_enc *e, int64_t v) {
  cfs_cbor_head(e, cfs_cbor_int_major(v), cfs_cbor_int_arg(v));
}

/* A float64 written directly (0xfb, big-endian bits), as cbor_encode_double does: the recorder
 * writes several per sample, so the call is worth saving. */
static inline void cfs_cbor_double(cfs_cbor_enc *e, double v) {
  if (e->full || e->cap - e->len < 9) {
    e->full = true;
    return;
  }
  uint64_t bits;
  memcpy(&bits, &v, sizeof bits);
  unsigned char *p = e->buf + e->len;
  p[0] = 0xfb;
  for (int i = 0; i < 8; i++)
    p[1 + i] = (unsigned char)(bits >> (56 - 8 * i));
  e->len += 9;
}

static inline void cfs_cbor_bool(cfs_cbor_enc *e, bool v) {
  if (!e->full) cfs_cbor_advance(e, cbor_encode_bool(v, e->buf + e->len, e->cap - e->len));
}

static inline void cfs_cbor_null(cfs_cbor_enc *e) {
  if (!e->full) cfs_cbor_advance(e, cbor_encode_null(e->buf + e->len, e->cap - e->len));
}

static inline void cfs_cbor_map(cfs_cbor_enc *e, size_t n) {
  cfs_cbor_head(e, 5, n);
}

static inline void cfs_cbor_array(cfs_cbor_enc *e, size_t n) {
  cfs_cbor_head(e, 4, n);
}

static inline void cfs_cbor_tag(cfs_cbor_enc *e, uint64_t tag) {
  cfs_cbor_head(e, 6, tag);
}

/* A byte string's head; the caller writes its n bytes next. */
static inline void cfs_cbor_bytes_start(cfs_cbor_enc *e, size_t n) {
  cfs_cbor_head(e, 2, n);
}

static inline void cfs_cbor_text(cfs_cbor_enc *e, const char *s) {
  size_t n = strlen(s);
  if (n < 24) { /* one-byte head (0x60 | length): every key and name cfsim writes */
    if (e->full || e->cap - e->len < n + 1) {
      e->full = true;
      return;
    }
    e->buf[e->len++] = (unsigned char)(0x60 | n);
    memcpy(e->buf + e->len, s, n);
    e->len += n;
    return;
  }
  cfs_cbor_head(e, 3, n);
  if (e->full) return;
  if (e->cap - e->len < n) {
    e->full = true;
    return;
  }
  memcpy(e->buf + e->len, s, n);
  e->len += n;
}

/* ---- decoding: one token at a time, pointing into the caller's data (cfs_cbor.c) ---- */

typedef enum {
  CFS_CBOR_UINT,
  CFS_CBOR_NEGINT, /* value is -1 - u */
  CFS_CBOR_FLOAT,
  CFS_CBOR_TEXT,
  CFS_CBOR_BYTES,
  CFS_CBOR_ARRAY,
  CFS_CBOR_MAP,
  CFS_CBOR_TAG,
  CFS_CBOR_BOOL,
  CFS_CBOR_NULL,
  CFS_CBOR_UNDEFINED,
  CFS_CBOR_INDEFINITE, /* start of an indefinite-length item: cfsim never writes these */
  CFS_CBOR_BREAK
} cfs_cbor_kind;

typedef struct {
  cfs_cbor_kind kind;
  uint64_t u; /* integer value, collection size or tag */
  double d;   /* a float of any width */
  bool b;
  const unsigned char *str; /* text and byte strings: into the data, not NUL-terminated */
  size_t len;
} cfs_cbor_token;

typedef enum {
  CFS_CBOR_OK,
  CFS_CBOR_TRUNCATED,       /* the data ends inside the item */
  CFS_CBOR_MALFORMED,       /* bytes that are not CBOR */
  CFS_CBOR_INDEFINITE_ITEM, /* an indefinite length or a break */
  CFS_CBOR_TOO_DEEP,        /* nested deeper than allowed */
  CFS_CBOR_FALSE_COUNT      /* an array or map claims more elements than the bytes left hold */
} cfs_cbor_status;

/* "unsigned integer", "text", ... for messages. */
const char *cfs_cbor_kind_name(cfs_cbor_kind kind);

/* Decodes the token at data[*pos] (the data ends at end) and moves *pos past it. */
cfs_cbor_status cfs_cbor_next(const unsigned char *data, size_t end, size_t *pos,
                              cfs_cbor_token *t);

/* Moves *pos past one whole data item (depth: its nesting level, max_depth: the deepest
 * allowed). On failure *bad is the offset of the offending token. Never loops on a false count
 * and never allocates. */
cfs_cbor_status cfs_cbor_skip(const unsigned char *data, size_t end, size_t *pos, int depth,
                              int max_depth, size_t *bad);

#endif
