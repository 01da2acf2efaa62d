#include "crtp.h"

#include <math.h>
#include <string.h>

uint8_t crtp_header(uint8_t port, uint8_t channel) {
  return (uint8_t)(((port & 0x0F) << 4) | (0x3 << 2) | (channel & 0x3));
}

void crtp_packet_init(crtp_packet *p, uint8_t port, uint8_t channel, const void *payload,
                      size_t len) {
  memset(p, 0, sizeof *p);
  p->port = port & 0x0F;
  p->channel = channel & 0x3;
  p->link_bits = 3;
  if (len > CRTP_MAX_PAYLOAD) len = CRTP_MAX_PAYLOAD;
  p->len = (uint8_t)len;
  if (payload && len) memcpy(p->data, payload, len);
}

int crtp_decode(const uint8_t *buf, size_t len, crtp_packet *out) {
  memset(out, 0, sizeof *out);
  if (!buf || len < 1 || len > CRTP_MAX_PACKET) return -1;
  out->port = buf[0] >> 4;
  out->link_bits = (buf[0] >> 2) & 0x3;
  out->channel = buf[0] & 0x3;
  out->len = (uint8_t)(len - 1);
  memcpy(out->data, buf + 1, len - 1);
  return 0;
}

size_t crtp_encode(const crtp_packet *p, uint8_t *buf, size_t cap) {
  if (p->len > CRTP_MAX_PAYLOAD || cap < 1u + p->len) return 0;
  buf[0] = (uint8_t)((p->port << 4) | ((p->link_bits & 0x3) << 2) | (p->channel & 0x3));
  memcpy(buf + 1, p->data, p->len);
  return 1u + p->len;
}

int crtp_is_null(const crtp_packet *p) {
  return p->port == CRTP_PORT_LINK && p->channel == 3;
}

uint32_t crtp_crc32(uint32_t crc, const void *data, size_t len) {
  const uint8_t *b = data;
  crc = ~crc;
  for (size_t i = 0; i < len; i++) {
    crc ^= b[i];
    for (int k = 0; k < 8; k++)
      crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

/* ---- little-endian floats ----------------------------------------------------------------- */

float crtp_get_f32(const uint8_t *b) {
  uint32_t u = crtp_get_u32(b);
  float f;
  memcpy(&f, &u, sizeof f);
  return f;
}

void crtp_put_f32(uint8_t *b, float f) {
  uint32_t u;
  memcpy(&u, &f, sizeof u);
  crtp_put_u32(b, u);
}

/* ---- log and param values ---------------------------------------------------------------- */

size_t crtp_log_type_size(uint8_t type) {
  switch (type) {
  case CRTP_LOG_UINT8:
  case CRTP_LOG_INT8:
    return 1;
  case CRTP_LOG_UINT16:
  case CRTP_LOG_INT16:
  case CRTP_LOG_FP16:
    return 2;
  case CRTP_LOG_UINT32:
  case CRTP_LOG_INT32:
  case CRTP_LOG_FLOAT:
    return 4;
  default:
    return 0;
  }
}

double crtp_fp16_to_double(uint16_t h) {
  int sign = h >> 15, exp = (h >> 10) & 0x1F, frac = h & 0x3FF;
  double v;
  if (exp == 0)
    v = ldexp((double)frac, -24); /* subnormal */
  else if (exp == 31)
    v = frac ? NAN : INFINITY;
  else
    v = ldexp(1.0 + (double)frac / 1024.0, exp - 15);
  return sign ? -v : v;
}

uint16_t crtp_double_to_fp16(double v) {
  uint16_t sign = signbit(v) ? 0x8000 : 0;
  double a = fabs(v);
  if (isnan(v)) return 0x7E00;
  if (a >= 65520.0) return sign | 0x7C00; /* rounds to infinity */
  if (a < ldexp(1.0, -14)) return sign | (uint16_t)lrint(a * ldexp(1.0, 24));
  int e;
  double m = frexp(a, &e); /* a = m * 2^e, m in [0.5, 1) */
  long frac = lrint((m * 2.0 - 1.0) * 1024.0);
  int exp = e - 1 + 15;
  if (frac == 1024) { /* rounding carried into the exponent */
    frac = 0;
    exp++;
  }
  if (exp >= 31) return sign | 0x7C00;
  return sign | (uint16_t)(exp << 10) | (uint16_t)frac;
}

int crtp_log_value_decode(uint8_t type, const uint8_t *b, size_t avail, double *out) {
  size_t n = crtp_log_type_size(type);
  if (n == 0 || avail < n) return -1;
  switch (type) {
  case CRTP_LOG_UINT8:
    *out = b[0];
    break;
  case CRTP_LOG_INT8:
    *out = (int8_t)b[0];
    break;
  case CRTP_LOG_UINT16:
    *out = crtp_get_u16(b);
    break;
  case CRTP_LOG_INT16:
    *out = (int16_t)crtp_get_u16(b);
    break;
  case CRTP_LOG_FP16:
    *out = crtp_fp16_to_double(crtp_get_u16(b));
    break;
  case CRTP_LOG_UINT32:
    *out = crtp_get_u32(b);
    break;
  case CRTP_LOG_INT32:
    *out = (int32_t)crtp_get_u32(b);
    break;
  default:
    *out = crtp_get_f32(b);
  }
  return (int)n;
}

static double saturate(double v, double lo, double hi) {
  if (!(v == v)) return 0;
  return v < lo ? lo : (v > hi ? hi : v);
}

int crtp_log_value_encode(uint8_t type, double v, uint8_t *b, size_t cap) {
  size_t n = crtp_log_type_size(type);
  if (n == 0 || cap < n) return -1;
  switch (type) {
  case CRTP_LOG_UINT8:
    b[0] = (uint8_t)lrint(saturate(v, 0, 255));
    break;
  case CRTP_LOG_INT8:
    b[0] = (uint8_t)(int8_t)lrint(saturate(v, -128, 127));
    break;
  case CRTP_LOG_UINT16:
    crtp_put_u16(b, (uint16_t)lrint(saturate(v, 0, 65535)));
    break;
  case CRTP_LOG_INT16:
    crtp_put_u16(b, (uint16_t)(int16_t)lrint(saturate(v, -32768, 32767)));
    break;
  case CRTP_LOG_FP16:
    crtp_put_u16(b, crtp_double_to_fp16(v));
    break;
  case CRTP_LOG_UINT32:
    crtp_put_u32(b, (uint32_t)llrint(saturate(v, 0, 4294967295.0)));
    break;
  case CRTP_LOG_INT32:
    crtp_put_u32(b, (uint32_t)(int32_t)llrint(saturate(v, -2147483648.0, 2147483647.0)));
    break;
  default:
    crtp_put_f32(b, (float)v);
  }
  return (int)n;
}

size_t crtp_param_type_size(uint8_t type) {
  switch (type & CRTP_PARAM_TYPE_MASK) {
  case CRTP_PARAM_INT8:
  case CRTP_PARAM_UINT8:
    return 1;
  case CRTP_PARAM_INT16:
  case CRTP_PARAM_UINT16:
  case CRTP_PARAM_FP16:
    return 2;
  case CRTP_PARAM_INT32:
  case CRTP_PARAM_UINT32:
  case CRTP_PARAM_FLOAT:
    return 4;
  case CRTP_PARAM_INT64:
  case CRTP_PARAM_UINT64:
  case CRTP_PARAM_DOUBLE:
    return 8;
  default:
    return 0;
  }
}

int crtp_param_value_decode(uint8_t type, const uint8_t *b, size_t avail, double *out) {
  size_t n = crtp_param_type_size(type);
  if (n == 0 || avail < n) return -1;
  uint64_t u64 = (uint64_t)crtp_get_u32(b) | (n == 8 ? (uint64_t)crtp_get_u32(b + 4) << 32 : 0);
  switch (type & CRTP_PARAM_TYPE_MASK) {
  case CRTP_PARAM_INT8:
    *out = (int8_t)b[0];
    break;
  case CRTP_PARAM_UINT8:
    *out = b[0];
    break;
  case CRTP_PARAM_INT16:
    *out = (int16_t)crtp_get_u16(b);
    break;
  case CRTP_PARAM_UINT16:
    *out = crtp_get_u16(b);
    break;
  case CRTP_PARAM_FP16:
    *out = crtp_fp16_to_double(crtp_get_u16(b));
    break;
  case CRTP_PARAM_INT32:
    *out = (int32_t)crtp_get_u32(b);
    break;
  case CRTP_PARAM_UINT32:
    *out = crtp_get_u32(b);
    break;
  case CRTP_PARAM_FLOAT:
    *out = crtp_get_f32(b);
    break;
  case CRTP_PARAM_INT64:
    *out = (double)(int64_t)u64;
    break;
  case CRTP_PARAM_UINT64:
    *out = (double)u64;
    break;
  default: {
    double d;
    memcpy(&d, &u64, sizeof d);
    *out = d;
  }
  }
  return (int)n;
}

/* ---- TOC ----------------------------------------------------------------------------------- */

int crtp_toc_info_parse(const crtp_packet *p, int is_log, crtp_toc_info *out) {
  memset(out, 0, sizeof *out);
  size_t need = is_log ? 9 : 7;
  if (p->channel != CRTP_CH_TOC || p->len < need || p->data[0] != CRTP_TOC_GET_INFO_V2) return -1;
  out->count = crtp_get_u16(p->data + 1);
  out->crc = crtp_get_u32(p->data + 3);
  if (is_log) {
    out->max_blocks = p->data[7];
    out->max_ops = p->data[8];
  }
  return 0;
}

/* A NUL-terminated string starting at data[*at] (before len) into out; advances *at. */
static int take_string(const uint8_t *data, size_t len, size_t *at, char *out, size_t cap) {
  size_t start = *at;
  const uint8_t *nul = start < len ? memchr(data + start, 0, len - start) : NULL;
  if (!nul) return -1;
  size_t n = (size_t)(nul - (data + start));
  if (n == 0 || n >= cap) return -1;
  memcpy(out, data + start, n);
  out[n] = '\0';
  *at = start + n + 1;
  return 0;
}

int crtp_toc_item_parse(const crtp_packet *p, crtp_toc_item *out) {
  memset(out, 0, sizeof *out);
  if (p->channel != CRTP_CH_TOC || p->len < 4 || p->data[0] != CRTP_TOC_GET_ITEM_V2) return -1;
  out->id = crtp_get_u16(p->data + 1);
  out->type = p->data[3];
  size_t at = 4;
  if (take_string(p->data, p->len, &at, out->group, sizeof out->group) != 0 ||
      take_string(p->data, p->len, &at, out->name, sizeof out->name) != 0) {
    memset(out, 0, sizeof *out);
    return -1;
  }
  return 0;
}

void crtp_toc_info_reply(crtp_packet *p, uint8_t port, const crtp_toc_info *info, int is_log) {
  uint8_t b[9] = {CRTP_TOC_GET_INFO_V2};
  crtp_put_u16(b + 1, info->count);
  crtp_put_u32(b + 3, info->crc);
  b[7] = info->max_blocks;
  b[8] = info->max_ops;
  crtp_packet_init(p, port, CRTP_CH_TOC, b, is_log ? 9 : 7);
}

int crtp_toc_item_reply(crtp_packet *p, uint8_t port, const crtp_toc_item *item) {
  size_t g = strlen(item->group), n = strlen(item->name);
  if (4 + g + 1 + n + 1 > CRTP_MAX_PAYLOAD) return -1;
  uint8_t b[CRTP_MAX_PAYLOAD] = {CRTP_TOC_GET_ITEM_V2};
  crtp_put_u16(b + 1, item->id);
  b[3] = item->type;
  memcpy(b + 4, item->group, g + 1);
  memcpy(b + 5 + g, item->name, n + 1);
  crtp_packet_init(p, port, CRTP_CH_TOC, b, 4 + g + 1 + n + 1);
  return 0;
}

void crtp_toc_info_request(crtp_packet *p, uint8_t port) {
  uint8_t b = CRTP_TOC_GET_INFO_V2;
  crtp_packet_init(p, port, CRTP_CH_TOC, &b, 1);
}

void crtp_toc_item_request(crtp_packet *p, uint8_t port, uint16_t id) {
  uint8_t b[3] = {CRTP_TOC_GET_ITEM_V2};
  crtp_put_u16(b + 1, id);
  crtp_packet_init(p, port, CRTP_CH_TOC, b, 3);
}

/* ---- log control and data ------------------------------------------------------------------ */

int crtp_log_create_request(crtp_packet *p, uint8_t block, const crtp_log_entry *e, int n) {
  if (n < 1 || n > CRTP_LOG_MAX_ENTRIES) return -1;
  uint8_t b[CRTP_MAX_PAYLOAD] = {CRTP_LOG_CREATE_BLOCK_V2, block};
  for (int i = 0; i < n; i++) {
    b[2 + 3 * i] = e[i].type;
    crtp_put_u16(b + 3 + 3 * i, e[i].id);
  }
  crtp_packet_init(p, CRTP_PORT_LOG, CRTP_CH_LOG_CONTROL, b, 2 + 3 * (size_t)n);
  return 0;
}

void crtp_log_start_request(crtp_packet *p, uint8_t block, unsigned period_ms) {
  unsigned tens = (period_ms + 5) / 10;
  uint8_t b[3] = {CRTP_LOG_START, block, (uint8_t)(tens < 1 ? 1 : (tens > 255 ? 255 : tens))};
  crtp_packet_init(p, CRTP_PORT_LOG, CRTP_CH_LOG_CONTROL, b, 3);
}

void crtp_log_reset_request(crtp_packet *p) {
  uint8_t b = CRTP_LOG_RESET;
  crtp_packet_init(p, CRTP_PORT_LOG, CRTP_CH_LOG_CONTROL, &b, 1);
}

int crtp_log_reply_parse(const crtp_packet *p, crtp_log_reply *out) {
  memset(out, 0, sizeof *out);
  if (p->port != CRTP_PORT_LOG || p->channel != CRTP_CH_LOG_CONTROL || p->len < 3) return -1;
  out->cmd = p->data[0];
  out->block = p->data[1];
  out->result = p->data[2];
  return 0;
}

int crtp_log_data_parse(const crtp_packet *p, crtp_log_data *out) {
  memset(out, 0, sizeof *out);
  if (p->port != CRTP_PORT_LOG || p->channel != CRTP_CH_LOG_DATA || p->len < 4) return -1;
  out->block = p->data[0];
  out->timestamp_ms =
      (uint32_t)p->data[1] | ((uint32_t)p->data[2] << 8) | ((uint32_t)p->data[3] << 16);
  out->values = p->data + 4;
  out->n_values_bytes = p->len - 4u;
  return 0;
}

int crtp_log_block_decode(const crtp_log_data *d, const uint8_t *types, int n, double *out) {
  size_t at = 0;
  for (int i = 0; i < n; i++) {
    int k = crtp_log_value_decode(types[i], d->values + at, d->n_values_bytes - at, &out[i]);
    if (k < 0) return -1;
    at += (size_t)k;
  }
  return at == d->n_values_bytes ? 0 : -1;
}

/* ---- params -------------------------------------------------------------------------------- */

void crtp_param_read_request(crtp_packet *p, uint16_t id) {
  uint8_t b[2];
  crtp_put_u16(b, id);
  crtp_packet_init(p, CRTP_PORT_PARAM, CRTP_CH_PARAM_READ, b, 2);
}

int crtp_param_read_parse(const crtp_packet *p, crtp_param_value *out) {
  memset(out, 0, sizeof *out);
  if (p->port != CRTP_PORT_PARAM || p->channel != CRTP_CH_PARAM_READ || p->len < 3) return -1;
  out->id = crtp_get_u16(p->data);
  out->status = p->data[2];
  out->value = p->data + 3;
  out->value_len = p->len - 3u;
  return 0;
}

/* ---- setpoints ----------------------------------------------------------------------------- */

void crtp_rpyt_encode(crtp_packet *p, const crtp_rpyt *sp) {
  uint8_t b[14];
  crtp_put_f32(b, sp->roll_deg);
  crtp_put_f32(b + 4, sp->pitch_deg);
  crtp_put_f32(b + 8, sp->yaw);
  crtp_put_u16(b + 12, sp->thrust);
  crtp_packet_init(p, CRTP_PORT_SETPOINT, 0, b, sizeof b);
}

int crtp_rpyt_decode(const crtp_packet *p, crtp_rpyt *out) {
  memset(out, 0, sizeof *out);
  if (p->port != CRTP_PORT_SETPOINT || p->channel != 0 || p->len != 14) return -1;
  out->roll_deg = crtp_get_f32(p->data);
  out->pitch_deg = crtp_get_f32(p->data + 4);
  out->yaw = crtp_get_f32(p->data + 8);
  out->thrust = crtp_get_u16(p->data + 12);
  return 0;
}

/* v into [-lim, lim] (NaN -> 0); counts a change. */
static double limit(double v, double lim, int *changed) {
  double out = saturate(v, -lim, lim);
  if (out != v) (*changed)++;
  return out;
}

int crtp_rpyt_make(const crtp_rpyt_limits *lim, double roll_deg, double pitch_deg, double yaw,
                   double thrust, crtp_rpyt *out) {
  int changed = 0;
  out->roll_deg = (float)limit(roll_deg, lim->max_tilt_deg, &changed);
  out->pitch_deg = (float)limit(pitch_deg, lim->max_tilt_deg, &changed);
  out->yaw = (float)limit(yaw, lim->max_yaw_rate_dps, &changed);
  double t = saturate(thrust, 0, lim->thrust_max > 65535 ? 65535 : lim->thrust_max);
  if (t != thrust) changed++;
  out->thrust = (uint16_t)lrint(t);
  return changed;
}

void crtp_stop_encode(crtp_packet *p) {
  uint8_t type = 0;
  crtp_packet_init(p, CRTP_PORT_SETPOINT_GENERIC, 0, &type, 1);
}

int crtp_is_stop(const crtp_packet *p) {
  return p->port == CRTP_PORT_SETPOINT_GENERIC && p->channel == 0 && p->len >= 1 && p->data[0] == 0;
}

/* data_go_to_2 of crtp_commander_high_level.c after the command byte: group mask, relative,
 * linear (u8 each), x, y, z, yaw, duration (f32, packed): 24 bytes in all. */
void crtp_hl_go_to_encode(crtp_packet *p, const crtp_hl_go_to *g) {
  uint8_t b[24] = {CRTP_HL_GO_TO_2, g->group_mask, (uint8_t)(g->relative != 0),
                   (uint8_t)(g->linear != 0)};
  const float f[5] = {g->pos_m[0], g->pos_m[1], g->pos_m[2], g->yaw_rad, g->duration_s};
  for (int i = 0; i < 5; i++)
    crtp_put_f32(b + 4 + 4 * i, f[i]);
  crtp_packet_init(p, CRTP_PORT_SETPOINT_HL, 0, b, sizeof b);
}

/* data_stop: the group mask after the command byte. */
void crtp_hl_stop_encode(crtp_packet *p, uint8_t group_mask) {
  const uint8_t b[2] = {CRTP_HL_STOP, group_mask};
  crtp_packet_init(p, CRTP_PORT_SETPOINT_HL, 0, b, sizeof b);
}

int crtp_hl_reply_parse(const crtp_packet *p, crtp_hl_reply *out) {
  if (p->port != CRTP_PORT_SETPOINT_HL || p->len != 4) return -1;
  out->cmd = p->data[0];
  out->result = p->data[3];
  return 0;
}

int crtp_param_write_encode(crtp_packet *p, uint16_t id, uint8_t type, double value) {
  uint8_t b[2 + 4];
  crtp_put_u16(b, id);
  size_t n = crtp_param_type_size(type);
  const int is_float = (type & CRTP_PARAM_TYPE_MASK) == CRTP_PARAM_FLOAT;
  if (is_float) {
    crtp_put_f32(b + 2, (float)value);
  } else {
    static const struct {
      uint8_t type;
      double lo, hi;
    } ints[] = {{CRTP_PARAM_INT8, INT8_MIN, INT8_MAX},    {CRTP_PARAM_UINT8, 0, UINT8_MAX},
                {CRTP_PARAM_INT16, INT16_MIN, INT16_MAX}, {CRTP_PARAM_UINT16, 0, UINT16_MAX},
                {CRTP_PARAM_INT32, INT32_MIN, INT32_MAX}, {CRTP_PARAM_UINT32, 0, UINT32_MAX}};
    size_t i = 0;
    while (i < sizeof ints / sizeof ints[0] && ints[i].type != (type & CRTP_PARAM_TYPE_MASK))
      i++;
    if (i == sizeof ints / sizeof ints[0] || !(value >= ints[i].lo && value <= ints[i].hi) ||
        value != floor(value))
      return -1;
    const uint32_t u = value < 0 ? (uint32_t)(int32_t)value : (uint32_t)value;
    for (size_t k = 0; k < n; k++)
      b[2 + k] = (uint8_t)(u >> (8 * k));
  }
  crtp_packet_init(p, CRTP_PORT_PARAM, CRTP_CH_PARAM_WRITE, b, 2 + n);
  return 0;
}

void crtp_ext_position_encode(crtp_packet *p, const float pos_m[3]) {
  uint8_t b[12];
  for (int k = 0; k < 3; k++)
    crtp_put_f32(b + 4 * k, pos_m[k]);
  crtp_packet_init(p, CRTP_PORT_LOCALIZATION, CRTP_LOC_EXT_POSITION, b, sizeof b);
}

void crtp_ext_pose_encode(crtp_packet *p, const float pos_m[3], const float quat_xyzw[4]) {
  uint8_t b[1 + 7 * 4] = {CRTP_LOC_EXT_POSE};
  for (int k = 0; k < 3; k++)
    crtp_put_f32(b + 1 + 4 * k, pos_m[k]);
  for (int k = 0; k < 4; k++)
    crtp_put_f32(b + 13 + 4 * k, quat_xyzw[k]);
  crtp_packet_init(p, CRTP_PORT_LOCALIZATION, CRTP_LOC_GENERIC, b, sizeof b);
}
