/* crtp: the CRTP packet codec (docs/model/cf2-firmware.md section 11, CRTP.md): header, ports, TOC
 * replies, log variable types and log data, parameter reads, the legacy RPYT setpoint and the
 * generic stop. Pure C: no I/O, no allocation. Every decoder takes untrusted bytes and checks
 * every length before it reads. */
#ifndef CRTP_H
#define CRTP_H

#include <stddef.h>
#include <stdint.h>

#define CRTP_MAX_PAYLOAD 30
#define CRTP_MAX_PACKET (1 + CRTP_MAX_PAYLOAD)
#define CRTP_NAME_LEN 32 /* group or variable name, with its NUL */

enum {
  CRTP_PORT_CONSOLE = 0,
  CRTP_PORT_PARAM = 2,
  CRTP_PORT_SETPOINT = 3, /* legacy roll/pitch/yaw/thrust, channel 0 */
  CRTP_PORT_MEM = 4,
  CRTP_PORT_LOG = 5,
  CRTP_PORT_LOCALIZATION = 6,
  CRTP_PORT_SETPOINT_GENERIC = 7,
  CRTP_PORT_SETPOINT_HL = 8,
  CRTP_PORT_SUPERVISOR = 9,
  CRTP_PORT_PLATFORM = 13,
  CRTP_PORT_LINK = 15
};

/* Little-endian fields of a payload (the wire's order whatever the host's). */
static inline uint16_t crtp_get_u16(const uint8_t *b) {
  return (uint16_t)(b[0] | (b[1] << 8));
}
static inline uint32_t crtp_get_u32(const uint8_t *b) {
  return (uint32_t)b[0] | ((uint32_t)b[1] << 8) | ((uint32_t)b[2] << 16) | ((uint32_t)b[3] << 24);
}
static inline void crtp_put_u16(uint8_t *b, uint16_t v) {
  b[0] = (uint8_t)v;
  b[1] = (uint8_t)(v >> 8);
}
static inline void crtp_put_u32(uint8_t *b, uint32_t v) {
  for (int i = 0; i < 4; i++)
    b[i] = (uint8_t)(v >> (8 * i));
}
float crtp_get_f32(const uint8_t *b);
void crtp_put_f32(uint8_t *b, float f);

/* channels of the log and param ports */
enum { CRTP_CH_TOC = 0, CRTP_CH_LOG_CONTROL = 1, CRTP_CH_LOG_DATA = 2 };
enum { CRTP_CH_PARAM_READ = 1, CRTP_CH_PARAM_WRITE = 2 };

/* TOC commands (log and param), log control commands */
enum { CRTP_TOC_GET_ITEM_V2 = 0x02, CRTP_TOC_GET_INFO_V2 = 0x03 };
enum {
  CRTP_LOG_DELETE = 0x02,
  CRTP_LOG_START = 0x03, /* period in 10 ms units, u8 (what cflib sends) */
  CRTP_LOG_STOP = 0x04,
  CRTP_LOG_RESET = 0x05,
  CRTP_LOG_CREATE_BLOCK_V2 = 0x06,
  CRTP_LOG_START_V2 = 0x08 /* period in ms, u16 */
};

/* log variable types */
enum {
  CRTP_LOG_UINT8 = 1,
  CRTP_LOG_UINT16 = 2,
  CRTP_LOG_UINT32 = 3,
  CRTP_LOG_INT8 = 4,
  CRTP_LOG_INT16 = 5,
  CRTP_LOG_INT32 = 6,
  CRTP_LOG_FLOAT = 7,
  CRTP_LOG_FP16 = 8
};
/* parameter type bytes (low bits; read-only and persistent flags are extra bits) */
enum {
  CRTP_PARAM_INT8 = 0x00,
  CRTP_PARAM_INT16 = 0x01,
  CRTP_PARAM_INT32 = 0x02,
  CRTP_PARAM_INT64 = 0x03,
  CRTP_PARAM_FP16 = 0x05,
  CRTP_PARAM_FLOAT = 0x06,
  CRTP_PARAM_DOUBLE = 0x07,
  CRTP_PARAM_UINT8 = 0x08,
  CRTP_PARAM_UINT16 = 0x09,
  CRTP_PARAM_UINT32 = 0x0A,
  CRTP_PARAM_UINT64 = 0x0B,
  CRTP_PARAM_TYPE_MASK = 0x0F
};

typedef struct {
  uint8_t port;      /* 0..15 */
  uint8_t channel;   /* 0..3 */
  uint8_t link_bits; /* the two middle header bits; 3 as cflib sends them, ignored on receipt */
  uint8_t len;       /* payload bytes, 0..30 */
  uint8_t data[CRTP_MAX_PAYLOAD];
} crtp_packet;

/* Header byte: port << 4 | link bits << 2 | channel (link bits 3, as cflib). */
uint8_t crtp_header(uint8_t port, uint8_t channel);
/* A packet for port/channel with len payload bytes (len <= 30; more is cut). */
void crtp_packet_init(crtp_packet *p, uint8_t port, uint8_t channel, const void *payload,
                      size_t len);

/* One datagram (header byte then payload) into out. 0, or -1 for an empty datagram or one
 * longer than 31 bytes (out is then zeroed). Never reads past len. */
int crtp_decode(const uint8_t *buf, size_t len, crtp_packet *out);
/* Header then payload into buf (cap >= 1 + len). Returns the bytes written, or 0 if it does not
 * fit. */
size_t crtp_encode(const crtp_packet *p, uint8_t *buf, size_t cap);
/* Port 15 channel 3 (headers 0xF3, 0xFF): the radio's polling packet. */
int crtp_is_null(const crtp_packet *p);

/* CRC-32 (IEEE 802.3 / zlib: reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF),
 * continued from crc (0 to start). */
uint32_t crtp_crc32(uint32_t crc, const void *data, size_t len);

/* Bytes of a log variable type, 0 for an unknown type. */
size_t crtp_log_type_size(uint8_t type);
/* IEEE 754 binary16 to double. */
double crtp_fp16_to_double(uint16_t h);
uint16_t crtp_double_to_fp16(double v);
/* One little-endian log value of type at bytes (avail of them) into *out. Returns its size, or
 * -1 for an unknown type or too few bytes. */
int crtp_log_value_decode(uint8_t type, const uint8_t *bytes, size_t avail, double *out);
/* The reverse (fakecf): v, rounded and saturated for integer types, into bytes (cap). Returns the
 * size, or -1. */
int crtp_log_value_encode(uint8_t type, double v, uint8_t *bytes, size_t cap);

/* Log TOC info reply [0x03, count u16, crc u32, max blocks u8, max ops u8] on port 5 ch 0. */
typedef struct {
  uint16_t count;
  uint32_t crc;
  uint8_t max_blocks, max_ops; /* log only; 0 for the param TOC */
} crtp_toc_info;
int crtp_toc_info_parse(const crtp_packet *p, int is_log, crtp_toc_info *out);
/* TOC item reply [0x02, id u16, type u8, "group\0", "name\0"] (log and param). */
typedef struct {
  uint16_t id;
  uint8_t type;
  char group[CRTP_NAME_LEN], name[CRTP_NAME_LEN];
} crtp_toc_item;
int crtp_toc_item_parse(const crtp_packet *p, crtp_toc_item *out);
/* The replies, for a device (fakecf): -1 if the names do not fit 30 bytes. */
void crtp_toc_info_reply(crtp_packet *p, uint8_t port, const crtp_toc_info *info, int is_log);
int crtp_toc_item_reply(crtp_packet *p, uint8_t port, const crtp_toc_item *item);
/* Requests: [0x03] and [0x02, id u16]. */
void crtp_toc_info_request(crtp_packet *p, uint8_t port);
void crtp_toc_item_request(crtp_packet *p, uint8_t port, uint16_t id);

/* Log control (port 5 ch 1). A block entry of CREATE_BLOCK_V2: [type u8, var id u16]. */
typedef struct {
  uint8_t type;
  uint16_t id;
} crtp_log_entry;
#define CRTP_LOG_MAX_ENTRIES 9 /* (30 - 2) / 3 per create request */
/* CREATE_BLOCK_V2 request; -1 if n entries do not fit one packet. */
int crtp_log_create_request(crtp_packet *p, uint8_t block, const crtp_log_entry *e, int n);
void crtp_log_start_request(crtp_packet *p, uint8_t block, unsigned period_ms); /* START, 10 ms */
void crtp_log_reset_request(crtp_packet *p);
/* A control reply [cmd, block id, errno]. */
typedef struct {
  uint8_t cmd, block, result;
} crtp_log_reply;
int crtp_log_reply_parse(const crtp_packet *p, crtp_log_reply *out);

/* Log data (port 5 ch 2): [block id u8, timestamp ms u24 LE, values]. values points into p. */
typedef struct {
  uint8_t block;
  uint32_t timestamp_ms;
  const uint8_t *values;
  size_t n_values_bytes;
} crtp_log_data;
int crtp_log_data_parse(const crtp_packet *p, crtp_log_data *out);
/* The block's values, one per entry type, in order. -1 if the bytes are fewer than the types
 * need or a type is unknown; extra bytes are an error too (the block is not what we asked). */
int crtp_log_block_decode(const crtp_log_data *d, const uint8_t *types, int n, double *out);

/* Param read (port 2 ch 1): request [id u16], reply [id u16, status u8, value]. */
void crtp_param_read_request(crtp_packet *p, uint16_t id);
typedef struct {
  uint16_t id;
  uint8_t status;
  const uint8_t *value;
  size_t value_len;
} crtp_param_value;
int crtp_param_read_parse(const crtp_packet *p, crtp_param_value *out);
/* Bytes of a param type (0 for unknown) and its value as a double. */
size_t crtp_param_type_size(uint8_t type);
int crtp_param_value_decode(uint8_t type, const uint8_t *bytes, size_t avail, double *out);

/* Param write (port 2 ch 2): [id u16, value] of the param's type; the firmware answers with
 * the request itself once the value is set. Integer types up to 32 bits and float; -1 for a
 * value the type cannot hold exactly or another type. */
int crtp_param_write_encode(crtp_packet *p, uint16_t id, uint8_t type, double value);

/* Localization (port 6), laid out as crtp_localization_service.h's packed structs:
 * external position, channel 0: struct CrtpExtPosition {x, y, z f32 [m]}, 12 bytes;
 * external pose, channel 1 (generic), type EXT_POSE (8) then struct CrtpExtPose
 * {x, y, z [m], qx, qy, qz, qw f32}, 29 bytes. cflib's send_extpos / send_extpose. */
enum { CRTP_LOC_EXT_POSITION = 0, CRTP_LOC_GENERIC = 1, CRTP_LOC_EXT_POSE = 8 };
void crtp_ext_position_encode(crtp_packet *p, const float pos_m[3]);
void crtp_ext_pose_encode(crtp_packet *p, const float pos_m[3], const float quat_xyzw[4]);

/* Legacy setpoint (port 3 ch 0), 14 bytes: roll f32 [deg], pitch f32 [deg, + = nose up], yaw f32
 * [deg/s, + = clockwise in the default rate mode], thrust u16. */
typedef struct {
  float roll_deg, pitch_deg, yaw;
  uint16_t thrust;
} crtp_rpyt;
void crtp_rpyt_encode(crtp_packet *p, const crtp_rpyt *sp);
int crtp_rpyt_decode(const crtp_packet *p, crtp_rpyt *out);

/* What a sender may put in a legacy setpoint: |roll|, |pitch| <= max_tilt_deg and
 * |yaw| <= max_yaw_rate_dps (finite), thrust 0..thrust_max. */
typedef struct {
  double max_tilt_deg, max_yaw_rate_dps, thrust_max;
} crtp_rpyt_limits;
/* Clamps roll, pitch, yaw (deg, deg/s) and thrust (PWM, rounded) into *out; NaN becomes 0.
 * Returns the number of fields that had to be changed (0: sent as asked). */
int crtp_rpyt_make(const crtp_rpyt_limits *lim, double roll_deg, double pitch_deg, double yaw,
                   double thrust, crtp_rpyt *out);

/* Generic setpoint "stop" (port 7 ch 0, type 0): motors off. */
void crtp_stop_encode(crtp_packet *p);
int crtp_is_stop(const crtp_packet *p);

/* High-level commander (port 8 ch 0), the commands cfsim-crtp sends, laid out as the firmware's
 * packed structs (crtp_commander_high_level.c). Every command is answered [cmd, byte 1, byte 2,
 * result]. */
enum { CRTP_HL_STOP = 3, CRTP_HL_GO_TO_2 = 12 };
typedef struct {
  uint8_t group_mask; /* 0: every Crazyflie */
  int relative, linear;
  float pos_m[3], yaw_rad, duration_s;
} crtp_hl_go_to;
void crtp_hl_go_to_encode(crtp_packet *p, const crtp_hl_go_to *g); /* 24 bytes */
void crtp_hl_stop_encode(crtp_packet *p, uint8_t group_mask);      /* motors off, planner idle */
typedef struct {
  uint8_t cmd, result; /* result: 0, or the firmware's error (errno, or 1 for the planner's no) */
} crtp_hl_reply;
int crtp_hl_reply_parse(const crtp_packet *p, crtp_hl_reply *out);

#endif
