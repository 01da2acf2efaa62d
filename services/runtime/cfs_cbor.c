/* cfs_cbor: the one CBOR decoder of the run log and the gateway wire codec (cfs_cbor.h).
 *
 * libcbor's streaming decoder (cbor_stream_decode) reports one token per call through
 * callbacks; here each callback only records the token, so nothing is allocated and every
 * error knows its byte offset. */
#include "cfs_cbor.h"

static cfs_cbor_token *tok(void *c) {
  return c;
}
static void on_uint(void *c, uint64_t v) {
  *tok(c) = (cfs_cbor_token){.kind = CFS_CBOR_UINT, .u = v};
}
static void on_uint8(void *c, uint8_t v) {
  on_uint(c, v);
}
static void on_uint16(void *c, uint16_t v) {
  on_uint(c, v);
}
static void on_uint32(void *c, uint32_t v) {
  on_uint(c, v);
}
static void on_negint(void *c, uint64_t v) {
  *tok(c) = (cfs_cbor_token){.kind = CFS_CBOR_NEGINT, .u = v};
}
static void on_negint8(void *c, uint8_t v) {
  on_negint(c, v);
}
static void on_negint16(void *c, uint16_t v) {
  on_negint(c, v);
}
static void on_negint32(void *c, uint32_t v) {
  on_negint(c, v);
}
static void on_text(void *c, cbor_data s, size_t n) {
  *tok(c) = (cfs_cbor_token){.kind = CFS_CBOR_TEXT, .str = s, .len = n};
}
static void on_bytes(void *c, cbor_data s, size_t n) {
  *tok(c) = (cfs_cbor_token){.kind = CFS_CBOR_BYTES, .str = s, .len = n};
}
static void on_array(void *c, size_t n) {
  *tok(c) = (cfs_cbor_token){.kind = CFS_CBOR_ARRAY, .u = n};
}
static void on_map(void *c, size_t n) {
  *tok(c) = (cfs_cbor_token){.kind = CFS_CBOR_MAP, .u = n};
}
static void on_tag(void *c, uint64_t v) {
  *tok(c) = (cfs_cbor_token){.kind = CFS_CBOR_TAG, .u = v};
}
static void on_double(void *c, double v) {
  *tok(c) = (cfs_cbor_token){.kind = CFS_CBOR_FLOAT, .d = v};
}
static void on_float(void *c, float v) {
  on_double(c, v);
}
static void on_bool(void *c, bool v) {
  *tok(c) = (cfs_cbor_token){.kind = CFS_CBOR_BOOL, .b = v};
}
static void on_null(void *c) {
  *tok(c) = (cfs_cbor_token){.kind = CFS_CBOR_NULL};
}
static void on_undefined(void *c) {
  *tok(c) = (cfs_cbor_token){.kind = CFS_CBOR_UNDEFINED};
}
static void on_indefinite(void *c) {
  *tok(c) = (cfs_cbor_token){.kind = CFS_CBOR_INDEFINITE};
}
static void on_break(void *c) {
  *tok(c) = (cfs_cbor_token){.kind = CFS_CBOR_BREAK};
}

static const struct cbor_callbacks token_callbacks = {
    .uint8 = on_uint8,
    .uint16 = on_uint16,
    .uint32 = on_uint32,
    .uint64 = on_uint,
    .negint8 = on_negint8,
    .negint16 = on_negint16,
    .negint32 = on_negint32,
    .negint64 = on_negint,
    .byte_string_start = on_indefinite,
    .byte_string = on_bytes,
    .string = on_text,
    .string_start = on_indefinite,
    .indef_array_start = on_indefinite,
    .array_start = on_array,
    .indef_map_start = on_indefinite,
    .map_start = on_map,
    .tag = on_tag,
    .float2 = on_float,
    .float4 = on_float,
    .float8 = on_double,
    .undefined = on_undefined,
    .null = on_null,
    .boolean = on_bool,
    .indef_break = on_break,
};

const char *cfs_cbor_kind_name(cfs_cbor_kind kind) {
  static const char *const names[] = {"unsigned integer",
                                      "negative integer",
                                      "float",
                                      "text",
                                      "byte string",
                                      "array",
                                      "map",
                                      "tag",
                                      "bool",
                                      "null",
                                      "undefined",
                                      "indefinite item",
                                      "break"};
  return (unsigned)kind < sizeof names / sizeof names[0] ? names[kind] : "unknown";
}

cfs_cbor_status cfs_cbor_next(const unsigned char *data, size_t end, size_t *pos,
                              cfs_cbor_token *t) {
  if (*pos >= end) return CFS_CBOR_TRUNCATED;
  *t = (cfs_cbor_token){.kind = CFS_CBOR_UNDEFINED};
  struct cbor_decoder_result r = cbor_stream_decode(data + *pos, end - *pos, &token_callbacks, t);
  if (r.status == CBOR_DECODER_NEDATA) return CFS_CBOR_TRUNCATED;
  if (r.status != CBOR_DECODER_FINISHED || r.read == 0) return CFS_CBOR_MALFORMED;
  *pos += r.read;
  return CFS_CBOR_OK;
}

cfs_cbor_status cfs_cbor_skip(const unsigned char *data, size_t end, size_t *pos, int depth,
                              int max_depth, size_t *bad) {
  size_t at = *pos;
  cfs_cbor_token t;
  cfs_cbor_status st = cfs_cbor_next(data, end, pos, &t);
  if (st != CFS_CBOR_OK) {
    *bad = at;
    return st;
  }
  if (t.kind == CFS_CBOR_INDEFINITE || t.kind == CFS_CBOR_BREAK) {
    *bad = at;
    return CFS_CBOR_INDEFINITE_ITEM;
  }
  if (depth >= max_depth) {
    *bad = at;
    return CFS_CBOR_TOO_DEEP;
  }
  uint64_t children = t.kind == CFS_CBOR_ARRAY ? t.u
                      : t.kind == CFS_CBOR_MAP ? t.u /* twice: key and value */
                      : t.kind == CFS_CBOR_TAG ? 1
                                               : 0;
  /* every element takes at least one byte (a map pair two): a count the data cannot hold is
   * refused before looping over it */
  if (children > (end - *pos) / (t.kind == CFS_CBOR_MAP ? 2 : 1)) {
    *bad = at;
    return CFS_CBOR_FALSE_COUNT;
  }
  for (uint64_t i = 0; i < children; i++) {
    st = cfs_cbor_skip(data, end, pos, depth + 1, max_depth, bad);
    if (st == CFS_CBOR_OK && t.kind == CFS_CBOR_MAP)
      st = cfs_cbor_skip(data, end, pos, depth + 1, max_depth, bad);
    if (st != CFS_CBOR_OK) return st;
  }
  return CFS_CBOR_OK;
}
