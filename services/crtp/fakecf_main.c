/* cfsim-fakecf: a Crazyflie stand-in on UDP, no DDS. It serves what cfsim-crtp (and the subset
 * of cflib in CRTP.md) needs -- link echo and null packets, platform version, the log and param
 * TOCs, log blocks (create, start, stop, reset) with data, parameter reads, legacy RPYT
 * setpoints with the firmware's thrust lock and the generic stop -- and flies the white-box model
 * (the physics, controller, sensors and estimator services of the scenario's profile, run by the
 * fused runner) in real time.
 *
 * A bridge task at the model's base rate stands where the trajectory client would: it paces the
 * run to the wall clock, serves the link, sends the log blocks that are due from the latest
 * State, Attitude and Imu, and hands the model the latest setpoint. The model waits at its
 * start position until the first setpoint with thrust; one flight per process: the stop setpoint
 * (or the supervisor's lock, or a signal) ends it. --events FILE writes the flight's events with
 * CLOCK_REALTIME stamps (for the safety test). */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cfs_cli.h"
#include "cfs_fused.h"
#include "cfs_sched.h"
#include "cfs_services.h"
#include "cfs_time.h"
#include "cfsim.h"
#include "controller_params.h"
#include "crtp.h"
#include "crtp_session.h"
#include "fw_params.h"
#include "gw_udp.h"

#define ME "cfsim-fakecf"
#define MAX_BLOCKS 16
#define MAX_OPS 128
#define MAX_PARAMS 64
#define PROTOCOL_VERSION 12
#define THRUST_MIN_RAW 1000  /* below: zero thrust (docs/model/cf2-firmware.md 4.3) */
#define THRUST_CAP_RAW 60000 /* the decoder's cap */
#define LEVEL_OUT_S 0.5      /* supervisor: setpoint older than this while flying: level out */
#define LOCK_S 2.0           /* ... older than this: motors stop, locked */
#define LINGER_S 0.3         /* after the stop: keep listening, counting setpoints with thrust */

typedef struct {
  int used, started;
  int n;
  int var[CRTP_LOG_MAX_ENTRIES * 2]; /* indices into the log TOC */
  uint8_t type[CRTP_LOG_MAX_ENTRIES * 2];
  double period_s, next_due;
} fake_block;

typedef struct {
  char group[CRTP_NAME_LEN], name[CRTP_NAME_LEN];
  double value;
} fake_param;

typedef struct {
  uint64_t packets, malformed, setpoints, clamped, log_sent, unsupported, after_stop_thrust,
      resumed_after_zero;
} fake_counts;

/* A mean and a maximum of delays, s. */
typedef struct {
  double sum_s, max_s;
  uint64_t n;
} fake_age;

static void age_add(fake_age *a, double age_s) {
  a->sum_s += age_s;
  if (age_s > a->max_s) a->max_s = age_s;
  a->n++;
}
static double age_mean_ms(const fake_age *a) {
  return a->n ? 1e3 * a->sum_s / (double)a->n : 0;
}

typedef struct {
  int fd;
  gw_udp_addr listen;
  struct sockaddr_in peer;
  int have_peer;
  int refuse_log;
  double log_period_ms; /* > 0: every block at this period, whatever the host asked */
  FILE *events;
  double start_wall;
  /* log and param TOCs */
  uint32_t log_crc, param_crc;
  fake_block block[MAX_BLOCKS];
  int n_params;
  fake_param param[MAX_PARAMS];
  /* commander */
  int thrust_locked, flying, stopped, locked_by_supervisor, zero_seen_after_flying;
  crtp_rpyt last;
  double last_setpoint_wall, stop_wall, yaw_sp_deg;
  /* the model's clock */
  int64_t base_rate_hz;
  double t0_wall;
  double vars[CRTP_N_VARS];
  int over;
  fake_counts n;
  fake_age behind;  /* the bridge's step after its model time on the wall clock (pacing) */
  fake_age log_age; /* log data sent after the wall time of the model step it is of */
} fakecf;

static volatile sig_atomic_t got_signal;
static void on_signal(int sig) {
  got_signal = sig;
}

static double wall_realtime(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void event(fakecf *f, const char *what) {
  if (!f->events) return;
  fprintf(f->events, "%.6f %s\n", wall_realtime(), what);
  fflush(f->events);
}

static void reply(fakecf *f, const crtp_packet *p) {
  uint8_t buf[CRTP_MAX_PACKET];
  size_t n = crtp_encode(p, buf, sizeof buf);
  if (n && f->have_peer) (void)gw_udp_send(f->fd, buf, n, &f->peer); /* a lost reply is re-asked */
}

/* ---- TOCs ------------------------------------------------------------------------------------ */

static void log_item(int i, crtp_toc_item *it) {
  memset(it, 0, sizeof *it);
  it->id = (uint16_t)i;
  it->type = CRTP_LOG_FLOAT;
  snprintf(it->group, sizeof it->group, "%s", crtp_var_group(i));
  snprintf(it->name, sizeof it->name, "%s", crtp_var_name(i));
}

static void param_item(const fakecf *f, int i, crtp_toc_item *it) {
  memset(it, 0, sizeof *it);
  it->id = (uint16_t)i;
  it->type = CRTP_PARAM_FLOAT;
  snprintf(it->group, sizeof it->group, "%s", f->param[i].group);
  snprintf(it->name, sizeof it->name, "%s", f->param[i].name);
}

/* CRC-32 over every item's type, group and name (NULs included), in id order. */
static uint32_t toc_crc(const crtp_toc_item *items, int n) {
  uint32_t crc = 0;
  for (int i = 0; i < n; i++) {
    crc = crtp_crc32(crc, &items[i].type, 1);
    crc = crtp_crc32(crc, items[i].group, strlen(items[i].group) + 1);
    crc = crtp_crc32(crc, items[i].name, strlen(items[i].name) + 1);
  }
  return crc;
}

/* The controller's numeric gains and settings of the profile as float params: attitude_* and
 * rate_* keys become the firmware's groups pid_attitude and pid_rate. */
static int load_params(fakecf *f, const cfs_scenario *sc, const cfs_run_params *run, char *err,
                       size_t errlen) {
  const cfs_param_table *t = run->profile == CFS_PROFILE_CF2FIRMWARE ? &fw_controller_param_table
                                                                     : &controller_param_table;
  void *values = calloc(1, t->struct_size);
  if (!values) return cfs_service_oom(err, errlen);
  if (cfs_scenario_apply(sc, t, values, err, errlen) != 0) {
    free(values);
    return -1;
  }
  size_t sec = strlen(t->section) + 1;
  for (size_t i = 0; i < t->n_defs && f->n_params < MAX_PARAMS; i++) {
    const cfs_param_def *d = &t->defs[i];
    if (d->type != CFS_PARAM_DOUBLE && d->type != CFS_PARAM_INT) continue;
    const char *key = d->key + sec, *group = t->section;
    if (strncmp(key, "attitude_", 9) == 0) {
      group = "pid_attitude";
      key += 9;
    } else if (strncmp(key, "rate_", 5) == 0) {
      group = "pid_rate";
      key += 5;
    }
    fake_param *p = &f->param[f->n_params];
    crtp_toc_item it = {.type = CRTP_PARAM_FLOAT};
    snprintf(it.group, sizeof it.group, "%s", group);
    snprintf(it.name, sizeof it.name, "%s", key);
    crtp_packet probe;
    if (crtp_toc_item_reply(&probe, CRTP_PORT_PARAM, &it) != 0) continue; /* too long a name */
    char text[64];
    cfs_params_format(d, values, text, sizeof text);
    snprintf(p->group, sizeof p->group, "%s", it.group);
    snprintf(p->name, sizeof p->name, "%s", it.name);
    p->value = strtod(text, NULL);
    f->n_params++;
  }
  free(values);
  crtp_toc_item items[MAX_PARAMS > CRTP_N_VARS ? MAX_PARAMS : CRTP_N_VARS];
  for (int i = 0; i < f->n_params; i++)
    param_item(f, i, &items[i]);
  f->param_crc = toc_crc(items, f->n_params);
  for (int i = 0; i < CRTP_N_VARS; i++)
    log_item(i, &items[i]);
  f->log_crc = toc_crc(items, CRTP_N_VARS);
  return 0;
}

/* ---- requests -------------------------------------------------------------------------------- */

static void on_toc(fakecf *f, const crtp_packet *q, int is_log) {
  crtp_packet r;
  if (q->len >= 1 && q->data[0] == CRTP_TOC_GET_INFO_V2) {
    crtp_toc_info info = {is_log ? CRTP_N_VARS : (uint16_t)f->n_params,
                          is_log ? f->log_crc : f->param_crc, is_log ? MAX_BLOCKS : 0,
                          is_log ? MAX_OPS : 0};
    crtp_toc_info_reply(&r, q->port, &info, is_log);
    reply(f, &r);
    return;
  }
  if (q->len >= 3 && q->data[0] == CRTP_TOC_GET_ITEM_V2) {
    int id = q->data[1] | (q->data[2] << 8);
    if (id < (is_log ? CRTP_N_VARS : f->n_params)) {
      crtp_toc_item it;
      if (is_log)
        log_item(id, &it);
      else
        param_item(f, id, &it);
      if (crtp_toc_item_reply(&r, q->port, &it) == 0) reply(f, &r);
      return;
    }
  }
  f->n.unsupported++;
}

static void control_reply(fakecf *f, uint8_t cmd, uint8_t block, uint8_t result) {
  uint8_t b[3] = {cmd, block, result};
  crtp_packet r;
  crtp_packet_init(&r, CRTP_PORT_LOG, CRTP_CH_LOG_CONTROL, b, 3);
  reply(f, &r);
}

static uint8_t create_block(fakecf *f, const crtp_packet *q) {
  uint8_t id = q->data[1];
  if (id >= MAX_BLOCKS) return ENOENT;
  if (f->refuse_log) return ENOMEM;
  fake_block *b = &f->block[id];
  if (b->used) return EEXIST;
  int n = (q->len - 2) / 3;
  size_t bytes = 0;
  if (n < 1 || (q->len - 2) % 3 != 0) return EINVAL;
  for (int k = 0; k < n; k++) {
    uint8_t type = q->data[2 + 3 * k];
    int var = q->data[3 + 3 * k] | (q->data[4 + 3 * k] << 8);
    if (var >= CRTP_N_VARS || crtp_log_type_size(type) == 0) return ENOENT;
    bytes += crtp_log_type_size(type);
    b->var[k] = var;
    b->type[k] = type;
  }
  if (bytes > CRTP_MAX_PAYLOAD - 4) return E2BIG;
  b->n = n;
  b->used = 1;
  b->started = 0;
  return 0;
}

static void on_log_control(fakecf *f, const crtp_packet *q) {
  if (q->len < 1) return;
  uint8_t cmd = q->data[0], id = q->len >= 2 ? q->data[1] : 0;
  fake_block *b = id < MAX_BLOCKS ? &f->block[id] : NULL;
  switch (cmd) {
  case CRTP_LOG_RESET:
    memset(f->block, 0, sizeof f->block);
    control_reply(f, cmd, 0, 0);
    return;
  case CRTP_LOG_CREATE_BLOCK_V2:
    if (q->len >= 2) control_reply(f, cmd, id, create_block(f, q));
    return;
  case CRTP_LOG_START:
  case CRTP_LOG_START_V2: {
    if (!b || !b->used || q->len < (cmd == CRTP_LOG_START ? 3 : 4)) {
      control_reply(f, cmd, id, ENOENT);
      return;
    }
    double ms =
        cmd == CRTP_LOG_START ? 10.0 * q->data[2] : (double)(q->data[2] | (q->data[3] << 8));
    if (f->log_period_ms > 0) ms = f->log_period_ms; /* --log-period-ms: a measurement aid */
    b->period_s = (ms < 1 ? 1 : ms) * 1e-3;
    b->next_due = cfs_now_s();
    b->started = 1;
    char what[64];
    snprintf(what, sizeof what, "log_started block=%u period_ms=%g", id, ms);
    event(f, what);
    control_reply(f, cmd, id, 0);
    return;
  }
  case CRTP_LOG_STOP:
  case CRTP_LOG_DELETE:
    if (!b || !b->used) {
      control_reply(f, cmd, id, ENOENT);
      return;
    }
    b->started = 0;
    if (cmd == CRTP_LOG_DELETE) b->used = 0;
    control_reply(f, cmd, id, 0);
    return;
  default:
    f->n.unsupported++;
  }
}

static void on_param_read(fakecf *f, const crtp_packet *q) {
  if (q->len < 2) return;
  int id = q->data[0] | (q->data[1] << 8);
  uint8_t b[7] = {q->data[0], q->data[1], 0};
  size_t len = 3;
  if (id < f->n_params) {
    float v = (float)f->param[id].value;
    memcpy(b + 3, &v, 4); /* little-endian host (x86, ARM): the wire's byte order */
    len = 7;
  } else {
    b[2] = ENOENT;
  }
  crtp_packet r;
  crtp_packet_init(&r, CRTP_PORT_PARAM, CRTP_CH_PARAM_READ, b, len);
  reply(f, &r);
}

static void on_platform(fakecf *f, const crtp_packet *q) {
  if (q->channel != 1 || q->len < 1) {
    f->n.unsupported++;
    return;
  }
  uint8_t b[CRTP_MAX_PAYLOAD] = {q->data[0]};
  size_t len = 1;
  if (q->data[0] == 0) {
    b[1] = PROTOCOL_VERSION;
    len = 2;
  } else if (q->data[0] == 1 || q->data[0] == 2) {
    const char *s = q->data[0] == 1 ? "cfsim-fakecf" : "CF2.1";
    memcpy(b + 1, s, strlen(s));
    len = 1 + strlen(s);
  }
  crtp_packet r;
  crtp_packet_init(&r, CRTP_PORT_PLATFORM, 1, b, len);
  reply(f, &r);
}

/* The RPYT decoder of crtp_commander_rpyt.c: the thrust lock, the 1000 floor, the 60000 cap. */
static void on_rpyt(fakecf *f, const crtp_packet *q) {
  crtp_rpyt sp;
  if (crtp_rpyt_decode(q, &sp) != 0 || !isfinite(sp.roll_deg) || !isfinite(sp.pitch_deg) ||
      !isfinite(sp.yaw)) {
    f->n.malformed++;
    return;
  }
  f->n.setpoints++;
  if (f->stopped) {
    if (sp.thrust > 0) f->n.after_stop_thrust++;
    return;
  }
  if (f->locked_by_supervisor) return;
  if (sp.thrust == 0 && f->thrust_locked) {
    f->thrust_locked = 0;
    event(f, "unlock");
  }
  if (sp.thrust >= THRUST_MIN_RAW && !f->thrust_locked && !f->flying) {
    f->flying = 1;
    event(f, "fly");
  }
  if (f->flying && sp.thrust == 0 && !f->zero_seen_after_flying) {
    f->zero_seen_after_flying = 1;
    event(f, "zero_thrust");
  } else if (f->zero_seen_after_flying && sp.thrust > 0) {
    f->n.resumed_after_zero++; /* the host's watchdog let go again */
    f->zero_seen_after_flying = 0;
    event(f, "thrust_resumed");
  }
  if (sp.thrust > THRUST_CAP_RAW) f->n.clamped++;
  f->last = sp;
  f->last_setpoint_wall = cfs_now_s();
}

static void on_packet(fakecf *f, const crtp_packet *q) {
  f->n.packets++;
  switch (q->port) {
  case CRTP_PORT_LINK:
    if (q->channel == 0 || q->channel == 3) reply(f, q); /* echo; null answered by null */
    return;
  case CRTP_PORT_PLATFORM:
    on_platform(f, q);
    return;
  case CRTP_PORT_LOG:
    if (q->channel == CRTP_CH_TOC)
      on_toc(f, q, 1);
    else if (q->channel == CRTP_CH_LOG_CONTROL)
      on_log_control(f, q);
    else
      f->n.unsupported++;
    return;
  case CRTP_PORT_PARAM:
    if (q->channel == CRTP_CH_TOC)
      on_toc(f, q, 0);
    else if (q->channel == CRTP_CH_PARAM_READ)
      on_param_read(f, q);
    else
      f->n.unsupported++;
    return;
  case CRTP_PORT_SETPOINT:
    if (q->channel == 0) on_rpyt(f, q);
    return;
  case CRTP_PORT_SETPOINT_GENERIC:
    if (crtp_is_stop(q)) {
      if (!f->stopped) {
        f->stopped = 1;
        f->stop_wall = cfs_now_s();
        event(f, "stop");
      }
    } else {
      f->n.unsupported++;
    }
    return;
  default:
    f->n.unsupported++;
  }
}

/* Every datagram waiting, the first waited for up to wait_s. */
static void serve(fakecf *f, double wait_s) {
  uint8_t buf[64];
  for (;; wait_s = 0) {
    struct sockaddr_in from;
    long n = gw_udp_recv(f->fd, buf, sizeof buf, wait_s, &from);
    if (n == 0 || (n < 0 && n != GW_UDP_UNREADABLE)) return;
    crtp_packet q;
    if (n == GW_UDP_UNREADABLE || crtp_decode(buf, (size_t)n, &q) != 0) {
      f->n.malformed++;
      continue;
    }
    if (!f->have_peer || memcmp(&from, &f->peer, sizeof from) != 0) {
      f->peer = from;
      f->have_peer = 1;
      event(f, "peer");
    }
    on_packet(f, &q);
  }
}

/* The blocks due by now, with the variables of the model step just taken, stamped with that
 * step's time on the firmware's clock (ms since it started): data_wall, the wall-clock time the
 * data is of (now on the pad). */
static void send_due_blocks(fakecf *f, double data_wall) {
  double now = cfs_now_s();
  uint32_t ms = (uint32_t)lrint((data_wall - f->start_wall) * 1e3) & 0xFFFFFF;
  for (int id = 0; id < MAX_BLOCKS; id++) {
    fake_block *b = &f->block[id];
    if (!b->used || !b->started || now < b->next_due) continue;
    b->next_due += b->period_s;
    if (b->next_due < now) b->next_due = now + b->period_s; /* fell behind: no burst */
    uint8_t d[CRTP_MAX_PAYLOAD] = {(uint8_t)id, (uint8_t)ms, (uint8_t)(ms >> 8),
                                   (uint8_t)(ms >> 16)};
    size_t at = 4;
    for (int k = 0; k < b->n; k++) {
      int w = crtp_log_value_encode(b->type[k], f->vars[b->var[k]], d + at, sizeof d - at);
      if (w < 0) break;
      at += (size_t)w;
    }
    crtp_packet r;
    crtp_packet_init(&r, CRTP_PORT_LOG, CRTP_CH_LOG_DATA, d, at);
    reply(f, &r);
    f->n.log_sent++;
    if (f->flying) age_add(&f->log_age, now - data_wall);
  }
}

/* What the firmware would log, from the model: position, velocity and quaternion of the truth
 * State (a motion-capture-fed estimate), roll/pitch/yaw of the onboard estimator, the gyro. */
static void take_model(fakecf *f, const cfsim_State *st, const cfsim_Attitude *att,
                       const cfsim_Imu *imu) {
  for (int k = 0; k < 3; k++) {
    f->vars[CRTP_V_X + k] = st->pos_m[k];
    f->vars[CRTP_V_VX + k] = st->vel_ms[k];
    f->vars[CRTP_V_ROLL + k] = att->rpy_deg[k];
  }
  for (int k = 0; k < 4; k++)
    f->vars[CRTP_V_QX + k] = st->quat_xyzw[k];
  f->vars[CRTP_V_RROLL] = imu->gyro_rads[0];
  f->vars[CRTP_V_RPITCH] = -imu->gyro_rads[1];
  f->vars[CRTP_V_RYAW] = imu->gyro_rads[2];
}

static void sleep_until(double t) {
  double d;
  while ((d = t - cfs_now_s()) > 0) {
    struct timespec ts = {(time_t)d, (long)((d - (double)(time_t)d) * 1e9)};
    nanosleep(&ts, NULL);
  }
}

static int bridge_step(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                       char *err, size_t errlen) {
  fakecf *f = self;
  cfsim_Setpoint *sp = out[0];
  take_model(f, in[0], in[1], in[2]);
  if (!f->flying) { /* on the pad (at the start position): serve until the first thrust */
    while (!f->flying && !f->stopped && !got_signal) {
      serve(f, 0.001);
      send_due_blocks(f, cfs_now_s());
    }
    f->t0_wall = cfs_now_s() - (double)ctx->tick / (double)f->base_rate_hz;
  } else {
    /* this step's model time on the wall clock: the log data of it goes out then, and what
     * arrived by then is the setpoint the controller takes at this tick (it runs after the
     * bridge, data order); nothing is held back longer */
    double tick_wall = f->t0_wall + (double)ctx->tick / (double)f->base_rate_hz;
    sleep_until(tick_wall);
    age_add(&f->behind, cfs_now_s() - tick_wall);
    serve(f, 0);
    send_due_blocks(f, tick_wall);
  }
  double now = cfs_now_s(), age = now - f->last_setpoint_wall;
  if (f->flying && !f->stopped && !f->locked_by_supervisor && age > LOCK_S) {
    f->locked_by_supervisor = 1;
    event(f, "supervisor_locked");
  }
  if (got_signal || (f->stopped && now - f->stop_wall > LINGER_S) || f->locked_by_supervisor) {
    f->over = 1;
    snprintf(err, errlen, "the flight is over");
    return -1;
  }
  memset(sp, 0, sizeof *sp);
  if (f->stopped || f->thrust_locked || f->last.thrust < THRUST_MIN_RAW) return 0;
  /* the default stabilisation modes: roll and pitch angles, yaw a rate (inverted) */
  f->yaw_sp_deg -= (double)f->last.yaw * ctx->dt_s;
  int level = age > LEVEL_OUT_S;
  sp->rpy_deg[0] = level ? 0 : f->last.roll_deg;
  sp->rpy_deg[1] = level ? 0 : f->last.pitch_deg;
  sp->rpy_deg[2] = f->yaw_sp_deg;
  sp->thrust_pwm = f->last.thrust > THRUST_CAP_RAW ? THRUST_CAP_RAW : f->last.thrust;
  return 0;
}

int main(int argc, char **argv) {
  const char *listen = NULL, *events = NULL, *refuse = NULL, *max_arg = NULL, *period_arg = NULL;
  const cfs_cli_option own[] = {{"listen", 1, &listen},
                                {"events", 1, &events},
                                {"refuse-log", 0, &refuse},
                                {"max-seconds", 1, &max_arg},
                                {"log-period-ms", 1, &period_arg}};
  const cfs_cli cli = {
      ME,
      "--listen udp://A.B.C.D:PORT --scenario NAME|FILE [--set key=value]...\n"
      "                    [--events FILE] [--refuse-log] [--max-seconds S]\n"
      "                    [--log-period-ms MS]\n"
      "  A Crazyflie stand-in over CRTP/UDP flying the scenario's white-box model in real\n"
      "  time; one flight, ended by the stop setpoint. --refuse-log refuses log blocks.\n"
      "  --log-period-ms streams every log block at MS whatever the host asked (cflib's\n"
      "  START is in 10 ms units): to measure what the 10 ms log period costs the loop.\n",
      own, 5, 0};
  cfs_scenario sc;
  int parsed = cfs_cli_parse(&cli, argc, argv, &sc, NULL);
  if (parsed >= 0) return parsed;
  int refuse_log = refuse != NULL;
  double max_seconds = max_arg ? strtod(max_arg, NULL) : 3600;
  double log_period_ms = period_arg ? strtod(period_arg, NULL) : 0;
  if (!listen || !(max_seconds > 0) || !(log_period_ms >= 0 && log_period_ms <= 2550)) {
    cfs_cli_usage(&cli);
    cfs_scenario_free(&sc);
    return CFS_EXIT_USAGE;
  }
  char err[1024];
  static fakecf fake;
  fakecf *f = &fake;
  f->fd = -1;
  f->thrust_locked = 1;
  f->refuse_log = refuse_log;
  f->log_period_ms = log_period_ms;
  f->start_wall = cfs_now_s();
  static const char *const roles[] = {"physics", "controller", "sensors", "estimator"};
  enum { N_MODEL = 4 };
  cfs_participant parts[N_MODEL + 1];
  memset(parts, 0, sizeof parts);
  int n_parts = 0, rc = CFS_EXIT_USAGE;
  cfs_run_params run;
  if (cfs_run_params_load(&sc, &run, err, sizeof err) != 0) goto out;
  if (run.vehicles != 1) {
    snprintf(err, sizeof err, "a Crazyflie is one vehicle: run.vehicles = %ld", run.vehicles);
    goto out;
  }
  if (load_params(f, &sc, &run, err, sizeof err) != 0) goto out;
  uint32_t rates[N_MODEL * CFS_MAX_TASKS];
  int n_rates = 0;
  for (int i = 0; i < N_MODEL; i++, n_parts++) {
    cfs_participant *p = &parts[i];
    snprintf(p->name, sizeof p->name, "%s", roles[i]);
    snprintf(p->role, sizeof p->role, "%s", roles[i]);
    if (cfs_service_find(roles[i])->create(p, &sc, &run, err, sizeof err) != 0) {
      n_parts++;
      goto out;
    }
    for (int k = 0; k < p->n_tasks; k++)
      rates[n_rates++] = p->tasks[k].rate_hz;
  }
  f->base_rate_hz = cfs_base_rate(rates, n_rates);
  cfs_participant *bridge = &parts[n_parts++];
  snprintf(bridge->name, sizeof bridge->name, "crtp-bridge");
  snprintf(bridge->role, sizeof bridge->role, "crtp-bridge");
  bridge->n_tasks = 1;
  bridge->tasks[0] =
      (cfs_task){.name = "bridge",
                 .rate_hz = (uint32_t)f->base_rate_hz,
                 .n_in = 3,
                 .in = {{"state", "State", 0}, {"attitude", "Attitude", 0}, {"imu", "Imu", 0}},
                 .n_out = 1,
                 .out = {{"setpoint", "Setpoint", 0}},
                 .step = bridge_step};
  bridge->self = f;
  rc = CFS_EXIT_ERROR;
  if (gw_udp_parse(listen, &f->listen, err, sizeof err) != 0 ||
      (f->fd = gw_udp_bind(&f->listen, err, sizeof err)) < 0)
    goto out;
  if (events && !(f->events = fopen(events, "w"))) {
    snprintf(err, sizeof err, "--events %s: %s", events, strerror(errno));
    goto out;
  }
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGINT, &sa, NULL);
  fprintf(stderr,
          ME ": listening on %s: %s profile, model base rate %" PRId64
             " Hz, %d log variables, %d params\n",
          f->listen.text, run.profile == CFS_PROFILE_CF2FIRMWARE ? "cf2firmware" : "paper2022",
          f->base_rate_hz, CRTP_N_VARS, f->n_params);
  cfs_run_params model_run = run;
  model_run.rows = (long)(max_seconds * (double)run.row_rate_hz);
  cfs_lineup lineup;
  memset(&lineup, 0, sizeof lineup);
  cfs_fused_result res;
  int frc = cfs_exec_fused(parts, n_parts, &sc, &model_run, &lineup, NULL, &res, err, sizeof err);
  if (frc != 0 && !f->over) goto out;
  rc = got_signal ? 128 + got_signal : CFS_EXIT_OK;
  event(f, "end");
  fprintf(stderr,
          ME ": flight over (%s): %" PRIu64 " packets, %" PRIu64 " setpoints (%" PRIu64
             " above the 60000 cap), %" PRIu64 " log data sent, malformed %" PRIu64
             ", unsupported %" PRIu64 ", thrust resumed after zero %" PRIu64
             ", setpoints with thrust after the stop %" PRIu64 "\n",
          got_signal ? "signal" : (f->stopped ? "stop setpoint" : "supervisor lock"), f->n.packets,
          f->n.setpoints, f->n.clamped, f->n.log_sent, f->n.malformed, f->n.unsupported,
          f->n.resumed_after_zero, f->n.after_stop_thrust);
  fprintf(stderr,
          ME ": pacing: a model step ran %.3f ms after its wall-clock time (mean; max %.2f); log "
             "data sent %.3f ms after the model step it is of (mean; max %.2f)\n",
          age_mean_ms(&f->behind), 1e3 * f->behind.max_s, age_mean_ms(&f->log_age),
          1e3 * f->log_age.max_s);
  err[0] = '\0';
out:
  if (err[0]) fprintf(stderr, ME ": %s\n", err);
  for (int i = 0; i < n_parts; i++)
    if (i < N_MODEL) cfs_participant_destroy(&parts[i]);
  if (f->fd >= 0) close(f->fd);
  if (f->events) fclose(f->events);
  cfs_scenario_free(&sc);
  return rc;
}
