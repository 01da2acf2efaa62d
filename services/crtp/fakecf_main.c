/* cfsim-fakecf: a Crazyflie stand-in on UDP, no DDS. crtp_device answers every port as the
 * firmware does (CRTP.md) and holds the firmware's commander; this adapter flies the white-box
 * model behind it in real time with the fused runner.
 *
 * cf2firmware (the default, scenario firmware/hover): the plant and IMU services, and in place of
 * the estimator and controller services one "firmware" task at the stabilizer's 1 kHz that is the
 * firmware: it serves the link, takes the commander's setpoint (legacy, generic, high-level),
 * runs fw_stabilizer (Mahony, PID cascade with position control, power distribution) and writes
 * the motors. paper2022 (a scenario of that profile, e.g. paper/lemniscate): the paper's
 * services, with a bridge task writing their Setpoint (roll, pitch, yaw, thrust) from the
 * commander's; setpoints that need position control have no paper2022 form and give zero thrust.
 *
 * The model waits at its start position (frozen at tick 0) until the host asks for thrust (a
 * setpoint with thrust, or a high-level takeoff / go_to / trajectory); one flight per process:
 * the stop setpoint, the end of a high-level landing, the supervisor's lock or a signal ends it,
 * and the link is served for --linger-s more with the last values. --events FILE writes the
 * flight's events with CLOCK_REALTIME stamps (for the safety test). */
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
#include "cfs_units.h"
#include "cfsim.h"
#include "controller_params.h"
#include "crtp.h"
#include "crtp_device.h"
#include "fw_params.h"
#include "fw_stabilizer.h"
#include "gw_udp.h"
#include "mocap.h"

#define ME "cfsim-fakecf"
#define DEFAULT_SCENARIO "firmware/hover"

typedef struct {
  uint64_t malformed, after_stop_thrust, resumed_after_zero, unflyable;
  uint64_t extpos_steps, extpos_unused_steps; /* firmware steps on the external position; not */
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
  double start_wall; /* the device's power-on: its clock and log timestamps count from here */
  crtp_device dev;
  int profile;
  uint64_t pad_tick; /* device ticks while the model waits on the pad */
  /* cf2firmware: the firmware task's model */
  fw_params fw;
  fw_stabilizer_state stab;
  /* paper2022 */
  double yaw_sp_deg;
  double start_pos_m[3];
  /* the flight */
  int flying, over, zero_seen_after_flying, was_landing;
  const char *why_over;
  double t0_wall;
  fake_counts n;
  fake_age behind;  /* the firmware step after its model time on the wall clock (pacing) */
  fake_age log_age; /* log data sent after the wall time of the model step it is of */
  /* --mocap: the room's motion-capture system, frames of the plant's true pose */
  int mocap_fd;
  double mocap_period_s, mocap_next_s; /* the device's clock */
  uint32_t mocap_frame;
  uint64_t mocap_sent;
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

static void send_packet(void *ctx, const crtp_packet *p) {
  fakecf *f = ctx;
  uint8_t buf[CRTP_MAX_PACKET];
  size_t n = crtp_encode(p, buf, sizeof buf);
  if (n && f->have_peer) (void)gw_udp_send(f->fd, buf, n, &f->peer); /* a lost reply is re-asked */
}

/* The device's clock: s since power-on. */
static double dev_now(const fakecf *f, double wall) {
  return wall - f->start_wall;
}

/* --mocap: a frame of the true pose when one is due (a motion-capture system watching the
 * vehicle, at its own rate on the wall clock; a lost frame is not sent again). */
static void mocap_frame(fakecf *f, double now_s, const double pos_m[3], const double quat_xyzw[4]) {
  if (f->mocap_fd < 0 || now_s < f->mocap_next_s) return;
  uint8_t b[MOCAP_FRAME_BYTES];
  mocap_frame_encode(f->mocap_frame++, pos_m, quat_xyzw, b);
  if (gw_udp_send(f->mocap_fd, b, sizeof b, NULL) == 0) f->mocap_sent++;
  f->mocap_next_s += f->mocap_period_s;
  if (f->mocap_next_s <= now_s) f->mocap_next_s = now_s + f->mocap_period_s; /* fell behind */
}

/* ---- what the adapter watches on the way in ------------------------------------------------- */

/* The legacy setpoint's safety events (as the realtime and safety tests read them). */
static void watch_rpyt(fakecf *f, const crtp_packet *q, int was_locked) {
  crtp_rpyt sp;
  if (crtp_rpyt_decode(q, &sp) != 0) return;
  if (f->over) {
    if (sp.thrust > 0) f->n.after_stop_thrust++;
    return;
  }
  if (was_locked && !f->dev.rpyt_thrust_locked) event(f, "unlock");
  if (f->flying && sp.thrust == 0 && !f->zero_seen_after_flying) {
    f->zero_seen_after_flying = 1;
    event(f, "zero_thrust");
  } else if (f->zero_seen_after_flying && sp.thrust > 0) {
    f->n.resumed_after_zero++; /* the host's watchdog let go again */
    f->zero_seen_after_flying = 0;
    event(f, "thrust_resumed");
  }
}

static void on_packet(fakecf *f, const crtp_packet *q, double now_s) {
  const int is_log_control = q->port == CRTP_PORT_LOG && q->channel == CRTP_CH_LOG_CONTROL;
  if (is_log_control && f->refuse_log && q->len >= 2 && q->data[0] == CRTP_LOG_CREATE_BLOCK_V2) {
    /* --refuse-log: out of block memory, as a full firmware says */
    const uint8_t b[3] = {q->data[0], q->data[1], ENOMEM};
    crtp_packet r;
    crtp_packet_init(&r, CRTP_PORT_LOG, CRTP_CH_LOG_CONTROL, b, 3);
    send_packet(f, &r);
    return;
  }
  const int was_locked = f->dev.rpyt_thrust_locked, was_stopped = f->dev.stop_seen;
  crtp_device_packet(&f->dev, q, now_s);
  if (q->port == CRTP_PORT_SETPOINT && q->channel == 0) watch_rpyt(f, q, was_locked);
  if (!was_stopped && f->dev.stop_seen) event(f, "stop");
  if (is_log_control && q->len >= 2 &&
      (q->data[0] == CRTP_LOG_START || q->data[0] == CRTP_LOG_START_V2)) {
    for (int i = 0; i < CRTP_DEVICE_BLOCKS; i++) {
      crtp_device_block *b = &f->dev.block[i];
      if (b->id != q->data[1] || !b->started) continue;
      if (f->log_period_ms > 0) { /* --log-period-ms: a measurement aid */
        b->period_s = f->log_period_ms * 1e-3;
        b->next_due_s = now_s;
      }
      char what[64];
      snprintf(what, sizeof what, "log_started block=%u period_ms=%g", q->data[1],
               b->period_s * 1e3);
      event(f, what);
    }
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
    on_packet(f, &q, dev_now(f, cfs_now_s()));
  }
}

static void send_logs(fakecf *f, double data_wall) {
  const uint64_t before = f->dev.n.log_sent;
  const uint32_t ms = (uint32_t)lrint(dev_now(f, data_wall) * 1e3) & 0xFFFFFF;
  crtp_device_send_logs(&f->dev, dev_now(f, cfs_now_s()), ms);
  if (f->flying)
    for (uint64_t k = before; k < f->dev.n.log_sent; k++)
      age_add(&f->log_age, cfs_now_s() - data_wall);
}

/* Does the commander ask for the motors to run? */
static int wants_thrust(const fakecf *f) {
  const crtp_device *d = &f->dev;
  const int hl = d->planner.state == CRTP_PLAN_FLYING || d->planner.state == CRTP_PLAN_LANDING;
  const fw_setpoint *sp = &d->setpoint;
  return !d->stop_seen && (hl || sp->thrust >= 1000 || sp->mode.z != FW_MODE_DISABLE);
}

/* On the pad (the model at tick 0, at the start position): serve until the host asks for thrust,
 * the device's tick running as the firmware's would. */
static void wait_on_pad(fakecf *f) {
  const double zero[3] = {0, 0, 0};
  /* what the estimate says of a vehicle standing at its start: there, still, level (not the
   * last flight's end) */
  double *v = f->dev.vars;
  for (int k = 0; k < 3; k++) {
    v[CDV_EST_X + k] = f->start_pos_m[k];
    v[CDV_EST_VX + k] = v[CDV_EST_ROLL + k] = v[CDV_STAB_ROLL + k] = 0.0;
  }
  v[CDV_EST_QX] = v[CDV_EST_QY] = v[CDV_EST_QZ] = 0.0;
  v[CDV_EST_QW] = 1.0;
  for (int k = 0; k < 4; k++)
    v[CDV_MOTOR_M1 + k] = 0.0;
  while (!f->flying && !f->dev.stop_seen && !got_signal) {
    serve(f, 0.001);
    const double now = dev_now(f, cfs_now_s());
    /* the estimate on the pad: the start, or the external position the Kalman filter takes */
    double est[3] = {f->start_pos_m[0], f->start_pos_m[1], f->start_pos_m[2]};
    (void)crtp_device_ext_position(&f->dev, now, est);
    for (int k = 0; k < 3; k++)
      v[CDV_EST_X + k] = est[k];
    fw_setpoint sp;
    crtp_device_setpoint(&f->dev, ++f->pad_tick, now, est, zero, 0.0, &sp);
    const double level[4] = {0, 0, 0, 1};
    mocap_frame(f, now, f->start_pos_m, level);
    send_logs(f, cfs_now_s());
    if (wants_thrust(f)) {
      f->flying = 1;
      event(f, "fly");
    }
  }
}

/* The wall time of this step (its model time on the wall clock): paced to it, and what arrived
 * by then is the setpoint of this step. index * dt is the model time whatever the runner's base
 * rate (the fused runner's base tick is finer than 1 kHz when the row rate is 240 Hz). */
static double pace(fakecf *f, const cfs_step_ctx *ctx) {
  if (!f->flying) {
    wait_on_pad(f);
    f->t0_wall = cfs_now_s() - (double)ctx->index * ctx->dt_s;
  }
  const double tick_wall = f->t0_wall + (double)ctx->index * ctx->dt_s;
  cfs_sleep_until(tick_wall);
  age_add(&f->behind, cfs_now_s() - tick_wall);
  serve(f, 0);
  return tick_wall;
}

/* Ends the flight (the step then fails with "the flight is over"). */
static int flight_over(fakecf *f, char *err, size_t errlen) {
  const crtp_device *d = &f->dev;
  if (got_signal)
    f->why_over = "signal";
  else if (d->stop_seen)
    f->why_over = "stop setpoint";
  else if (d->locked_by_supervisor)
    f->why_over = "supervisor lock";
  else if (crtp_device_param_value(d, CDP_STAB_STOP) != 0)
    f->why_over = "stabilizer.stop";
  else if (f->was_landing && d->planner.state == CRTP_PLAN_IDLE)
    f->why_over = "landed";
  f->was_landing = d->planner.state == CRTP_PLAN_LANDING;
  if (!f->why_over) return 0;
  if (d->locked_by_supervisor) event(f, "supervisor_locked");
  f->over = 1;
  snprintf(err, errlen, "the flight is over");
  return -1;
}

/* ---- cf2firmware: the firmware task --------------------------------------------------------- */

static void fw_vars(fakecf *f, const cfsim_State *st, const fw_stabilizer_input *in,
                    const fw_stabilizer_output *out) {
  double *v = f->dev.vars;
  const fw_controller_state *c = &f->stab.controller;
  for (int k = 0; k < 3; k++) {
    v[CDV_STAB_ROLL + k] = out->state.attitude_deg[k];
    v[CDV_EST_ROLL + k] = out->state.attitude_deg[k];
    v[CDV_EST_X + k] = out->state.position_m[k];
    v[CDV_EST_VX + k] = out->state.velocity_ms[k];
    v[CDV_GYRO_X + k] = in->sensors.gyro_dps[k];
    v[CDV_ACC_X + k] = in->sensors.acc_g[k];
    v[CDV_CTL_R_ROLL + k] = in->sensors.gyro_dps[k] * CFS_DEG_TO_RAD;
    v[CDV_CTL_ROLL + k] = c->attitude_desired_deg[k];
    v[CDV_CTL_ROLL_RATE + k] = c->rate_desired_dps[k];
  }
  v[CDV_CTL_R_PITCH] = -v[CDV_CTL_R_PITCH]; /* controller.r_pitch: the legacy sign */
  (void)st;
  for (int k = 0; k < 4; k++) {
    v[CDV_EST_QX + k] = out->state.quat_xyzw[k];
    v[CDV_MOTOR_M1 + k] = out->motor_ratio[k];
  }
  v[CDV_EST_AZ] = in->sensors.acc_g[2] - 1.0; /* the complementary estimator's vertical acc */
  v[CDV_STAB_THRUST] = out->control.thrust;
  v[CDV_CTL_CMD_THRUST] = out->control.thrust;
  v[CDV_CTL_CMD_ROLL] = out->control.roll;
  v[CDV_CTL_CMD_PITCH] = out->control.pitch;
  v[CDV_CTL_CMD_YAW] = out->control.yaw;
  v[CDV_CTL_ACTUATOR_THRUST] = c->actuator_thrust;
  v[CDV_PM_VBAT] = in->battery_v;
  v[CDV_PM_STATE] = 0; /* battery */
}

static int firmware_step(void *self, const cfs_step_ctx *ctx, const void *const *in,
                         void *const *out, char *err, size_t errlen) {
  fakecf *f = self;
  const cfsim_State *st = in[0];
  const cfsim_Imu *imu = in[1];
  cfsim_Motors *m = out[0];
  const double tick_wall = pace(f, ctx), now = dev_now(f, tick_wall);
  fw_stabilizer_input sin;
  memset(&sin, 0, sizeof sin);
  const double g = f->fw.sensors.gravity_ms2;
  for (int k = 0; k < 3; k++) {
    sin.sensors.gyro_dps[k] = imu->gyro_rads[k] * CFS_RAD_TO_DEG;
    sin.sensors.acc_g[k] = imu->acc_ms2[k] / g;
    /* position and velocity: a motion-capture-fed estimate (the truth); the position is the
     * external one the host sends (port 6) while it is fresh and the Kalman estimator is
     * selected, as only the firmware's Kalman filter reads it */
    sin.position_m[k] = st->pos_m[k];
    sin.velocity_ms[k] = st->vel_ms[k];
  }
  if (crtp_device_ext_position(&f->dev, now, sin.position_m))
    f->n.extpos_steps++;
  else if (f->dev.have_extpos && f->flying)
    f->n.extpos_unused_steps++;
  sin.battery_v = f->fw.plant.motor.battery_v;
  fw_setpoint sp;
  crtp_device_setpoint(&f->dev, f->stab.tick, now, sin.position_m, sin.velocity_ms,
                       f->stab.state.attitude_deg[2], &sp);
  fw_stabilizer_output o;
  fw_stabilizer_step(&f->fw, &f->stab, &sp, &sin, &o);
  memset(m, 0, sizeof *m);
  f->dev.flying = 0;
  for (int k = 0; k < FW_MOTORS; k++) {
    m->pwm[k] = o.motor_ratio[k];
    if (o.motor_ratio[k] > 0) f->dev.flying = 1;
  }
  fw_vars(f, st, &sin, &o);
  mocap_frame(f, now, st->pos_m, st->quat_xyzw);
  send_logs(f, tick_wall);
  return flight_over(f, err, errlen);
}

/* ---- paper2022: the bridge writes the paper controller's Setpoint ---------------------------- */

static void paper_vars(fakecf *f, const cfsim_State *st, const cfsim_Attitude *att,
                       const cfsim_Imu *imu) {
  double *v = f->dev.vars;
  for (int k = 0; k < 3; k++) {
    v[CDV_EST_X + k] = st->pos_m[k];
    v[CDV_EST_VX + k] = st->vel_ms[k];
    v[CDV_EST_ROLL + k] = v[CDV_STAB_ROLL + k] = att->rpy_deg[k];
    v[CDV_GYRO_X + k] = imu->gyro_rads[k] * CFS_RAD_TO_DEG;
    v[CDV_ACC_X + k] = imu->acc_ms2[k] / 9.81;
    v[CDV_CTL_R_ROLL + k] = imu->gyro_rads[k];
  }
  v[CDV_CTL_R_PITCH] = -imu->gyro_rads[1];
  for (int k = 0; k < 4; k++)
    v[CDV_EST_QX + k] = st->quat_xyzw[k];
}

static int bridge_step(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                       char *err, size_t errlen) {
  fakecf *f = self;
  cfsim_Setpoint *out_sp = out[0];
  const cfsim_State *st = in[0];
  paper_vars(f, st, in[1], in[2]);
  const double tick_wall = pace(f, ctx), now = dev_now(f, tick_wall);
  mocap_frame(f, now, st->pos_m, st->quat_xyzw);
  fw_setpoint sp;
  crtp_device_setpoint(&f->dev, (uint64_t)ctx->index + 1, now, st->pos_m, st->vel_ms,
                       f->dev.vars[CDV_EST_YAW], &sp);
  send_logs(f, tick_wall);
  if (flight_over(f, err, errlen) != 0) return -1;
  memset(out_sp, 0, sizeof *out_sp);
  const int attitude_only = sp.mode.x == FW_MODE_DISABLE && sp.mode.y == FW_MODE_DISABLE &&
                            sp.mode.z == FW_MODE_DISABLE && sp.mode.roll == FW_MODE_ABS &&
                            sp.mode.pitch == FW_MODE_ABS && sp.mode.quat == FW_MODE_DISABLE;
  f->dev.flying = 0;
  if (!attitude_only) {
    if (sp.mode.z != FW_MODE_DISABLE || sp.thrust > 0) f->n.unflyable++;
    return 0; /* no position control in the paper's model: motors off */
  }
  if (sp.mode.yaw == FW_MODE_VELOCITY)
    f->yaw_sp_deg += sp.attitude_rate_dps[2] * ctx->dt_s;
  else if (sp.mode.yaw == FW_MODE_ABS)
    f->yaw_sp_deg = sp.attitude_deg[2];
  out_sp->rpy_deg[0] = sp.attitude_deg[0];
  out_sp->rpy_deg[1] = sp.attitude_deg[1];
  out_sp->rpy_deg[2] = f->yaw_sp_deg;
  out_sp->thrust_pwm = sp.thrust;
  f->dev.flying = sp.thrust > 0;
  return 0;
}

/* ---- params bound to the model -------------------------------------------------------------- */

static void bind_pid(crtp_device *d, int first, fw_pid_gains *g) {
  crtp_device_bind(d, first, &g->kp);
  crtp_device_bind(d, first + 1, &g->ki);
  crtp_device_bind(d, first + 2, &g->kd);
  crtp_device_bind(d, first + 3, &g->kff);
}

/* cf2firmware: the params are the model's own numbers (a write changes the next step). */
static void bind_firmware_params(fakecf *f) {
  crtp_device *d = &f->dev;
  fw_params *p = &f->fw;
  static const int att[3] = {CDP_ATT_ROLL_KP, CDP_ATT_PITCH_KP, CDP_ATT_YAW_KP};
  static const int rate[3] = {CDP_RATE_ROLL_KP, CDP_RATE_PITCH_KP, CDP_RATE_YAW_KP};
  static const int vel[3] = {CDP_VEL_VX_KP, CDP_VEL_VY_KP, CDP_VEL_VZ_KP};
  static const int pos[3] = {CDP_POS_X_KP, CDP_POS_Y_KP, CDP_POS_Z_KP};
  for (int k = 0; k < 3; k++) {
    bind_pid(d, att[k], &p->controller.attitude[k]);
    bind_pid(d, rate[k], &p->controller.rate[k]);
    bind_pid(d, vel[k], &p->position.vel[k]);
    bind_pid(d, pos[k], &p->position.pos[k]);
  }
  crtp_device_bind(d, CDP_ATT_YAW_MAX_DELTA, &p->controller.yaw_max_delta_deg);
  crtp_device_bind(d, CDP_POS_THRUST_BASE, &p->position.thrust_base);
  crtp_device_bind(d, CDP_POS_THRUST_MIN, &p->position.thrust_min);
  crtp_device_bind(d, CDP_POS_R_LIMIT, &p->position.roll_limit_deg);
  crtp_device_bind(d, CDP_POS_P_LIMIT, &p->position.pitch_limit_deg);
  crtp_device_bind(d, CDP_POS_X_VEL_MAX, &p->position.vel_max_ms[0]);
  crtp_device_bind(d, CDP_POS_Y_VEL_MAX, &p->position.vel_max_ms[1]);
  crtp_device_bind(d, CDP_POS_Z_VEL_MAX, &p->position.vel_max_ms[2]);
}

/* paper2022: the paper controller's attitude and rate gains as pid_attitude / pid_rate (read
 * only in effect: the paper controller service keeps its own copy). */
static int bind_paper_params(fakecf *f, const cfs_scenario *sc, char *err, size_t errlen) {
  static controller_params cp;
  if (cfs_scenario_apply(sc, &controller_param_table, &cp, err, errlen) != 0) return -1;
  crtp_device *d = &f->dev;
  static const char *const keys[] = {"attitude_roll", "attitude_pitch", "attitude_yaw",
                                     "rate_roll",     "rate_pitch",     "rate_yaw"};
  static const int first[] = {CDP_ATT_ROLL_KP,  CDP_ATT_PITCH_KP,  CDP_ATT_YAW_KP,
                              CDP_RATE_ROLL_KP, CDP_RATE_PITCH_KP, CDP_RATE_YAW_KP};
  static const char *const gains[] = {"kp", "ki", "kd"};
  for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
    for (int g = 0; g < 3; g++) {
      char key[96];
      snprintf(key, sizeof key, "controller.%s_%s", keys[i], gains[g]);
      const cfs_param_def *def = cfs_params_find(&controller_param_table, key);
      if (!def || def->type != CFS_PARAM_DOUBLE) continue;
      d->param[first[i] + g].value = d->param[first[i] + g].default_value =
          *(const double *)((const char *)&cp + def->offset);
    }
  return 0;
}

/* ---- more than one flight ------------------------------------------------------------------ */

/* Between flights: the model's participants built again from the scenario (the vehicle at its
 * start, at rest), the firmware task's state initialised as at power-on of the stabilizer, and
 * the adapter's flight flags cleared. The device is not reset: a Crazyflie stays powered between
 * host connections (params written stay written). */
static int next_flight(fakecf *f, cfs_participant *parts, int n_model, const char *const *roles,
                       const cfs_scenario *sc, const cfs_run_params *run, char *err,
                       size_t errlen) {
  for (int i = 0; i < n_model; i++) {
    cfs_participant_destroy(&parts[i]);
    memset(&parts[i], 0, sizeof parts[i]);
    snprintf(parts[i].name, sizeof parts[i].name, "%s", roles[i]);
    snprintf(parts[i].role, sizeof parts[i].role, "%s", roles[i]);
    if (cfs_service_find(roles[i])->create(&parts[i], sc, run, err, errlen) != 0) return -1;
  }
  if (f->profile == CFS_PROFILE_CF2FIRMWARE && fw_stabilizer_init(&f->fw, &f->stab) != 0) {
    snprintf(err, errlen, "fw_stabilizer: cannot initialise it again");
    return -1;
  }
  f->flying = f->over = f->zero_seen_after_flying = f->was_landing = 0;
  f->why_over = NULL;
  f->dev.stop_seen = 0; /* the stop setpoint stopped the motors; it locks nothing */
  f->dev.flying = 0;
  f->yaw_sp_deg = 0;
  event(f, "next_flight");
  return 0;
}

/* ---- main --------------------------------------------------------------------------------- */

int main(int argc, char **argv) {
  const char *listen = NULL, *events = NULL, *refuse = NULL, *max_arg = NULL, *period_arg = NULL,
             *linger_arg = NULL, *flights_arg = NULL, *mocap_arg = NULL, *mocap_hz_arg = NULL;
  const cfs_cli_option own[] = {{"listen", 1, &listen},
                                {"events", 1, &events},
                                {"refuse-log", 0, &refuse},
                                {"max-seconds", 1, &max_arg},
                                {"log-period-ms", 1, &period_arg},
                                {"linger-s", 1, &linger_arg},
                                {"flights", 1, &flights_arg},
                                {"mocap", 1, &mocap_arg},
                                {"mocap-hz", 1, &mocap_hz_arg}};
  const cfs_cli cli = {
      ME,
      "--listen udp://A.B.C.D:PORT [--scenario NAME|FILE] [--set key=value]...\n"
      "                    [--events FILE] [--refuse-log] [--max-seconds S]\n"
      "                    [--log-period-ms MS] [--linger-s S] [--flights N]\n"
      "                    [--mocap udp://A.B.C.D:PORT [--mocap-hz HZ]]\n"
      "  A Crazyflie stand-in over CRTP/UDP flying the scenario's white-box model in real\n"
      "  time (default scenario " DEFAULT_SCENARIO ": the cf2firmware profile, resting on the\n"
      "  floor); a flight is ended by the stop setpoint, a high-level landing or the\n"
      "  supervisor; the link is then served for --linger-s (0.3). --flights N: N flights\n"
      "  (default 1; 0: until a signal), each from the start position, the device staying\n"
      "  powered between them. --refuse-log refuses log blocks. --log-period-ms streams\n"
      "  every log block at MS whatever the host asked (cflib's START is in 10 ms units): to\n"
      "  measure what the 10 ms log period costs the loop. --mocap: a motion-capture system\n"
      "  watching the vehicle sends frames of its true pose there at HZ (100; the frame\n"
      "  datagram of services/mocap/mocap.h), for cfsim-mocap's UDP source.\n",
      own, 9, 0};
  /* no --scenario: the firmware profile's hover scenario */
  int has_scenario = 0;
  for (int i = 1; i < argc; i++)
    if (strcmp(argv[i], "--scenario") == 0) has_scenario = 1;
  char **args = calloc((size_t)argc + 3, sizeof *args);
  if (!args) return CFS_EXIT_ERROR;
  for (int i = 0; i < argc; i++)
    args[i] = argv[i];
  int n_args = argc;
  if (!has_scenario) {
    args[n_args++] = "--scenario";
    args[n_args++] = DEFAULT_SCENARIO;
  }
  cfs_scenario sc;
  int parsed = cfs_cli_parse(&cli, n_args, args, &sc, NULL);
  free(args);
  if (parsed >= 0) return parsed;
  double max_seconds = max_arg ? strtod(max_arg, NULL) : 3600;
  double log_period_ms = period_arg ? strtod(period_arg, NULL) : 0;
  double linger_s = linger_arg ? strtod(linger_arg, NULL) : 0.3;
  char *flights_end = NULL;
  long n_flights = flights_arg ? strtol(flights_arg, &flights_end, 10) : 1;
  if (flights_arg && (*flights_end != '\0' || n_flights < 0)) n_flights = -1;
  char *mocap_hz_end = NULL;
  double mocap_hz = mocap_hz_arg ? strtod(mocap_hz_arg, &mocap_hz_end) : 100;
  if (mocap_hz_arg && *mocap_hz_end != '\0') mocap_hz = -1;
  if (!listen || !(max_seconds > 0) || !(log_period_ms >= 0 && log_period_ms <= 2550) ||
      !(linger_s >= 0 && linger_s <= 60) || n_flights < 0 || !(mocap_hz >= 1 && mocap_hz <= 1000)) {
    cfs_cli_usage(&cli);
    cfs_scenario_free(&sc);
    return CFS_EXIT_USAGE;
  }
  char err[1024] = "";
  static fakecf fake;
  fakecf *f = &fake;
  f->fd = -1;
  f->mocap_fd = -1;
  f->mocap_period_s = 1.0 / mocap_hz;
  f->refuse_log = refuse != NULL;
  f->log_period_ms = log_period_ms;
  f->start_wall = cfs_now_s();
  crtp_device_init(&f->dev, send_packet, f);
  enum { MAX_MODEL = 8 };
  cfs_participant parts[MAX_MODEL + 1];
  memset(parts, 0, sizeof parts);
  int n_parts = 0, n_model = 0, rc = CFS_EXIT_USAGE;
  cfs_run_params run;
  if (cfs_run_params_load(&sc, &run, err, sizeof err) != 0) goto out;
  /* A Crazyflie waits on the floor: with the cf2firmware model the vehicle starts resting on
   * the ground (fw_motor.floor = 1, run.start_z = the ground height) unless the scenario or a
   * --set names fw_motor.floor (0: frozen in the air at run.start_z until the host asks for
   * thrust, as before; 1: dropped from run.start_z onto the floor). */
  if (run.profile == CFS_PROFILE_CF2FIRMWARE && !cfs_scenario_get(&sc, "fw_motor.floor")) {
    const char *ground = cfs_scenario_get(&sc, "fw_motor.ground_height");
    char start_z[96];
    snprintf(start_z, sizeof start_z, "run.start_z=%s", ground ? ground : "0");
    if (cfs_scenario_set(&sc, "fw_motor.floor=1", err, sizeof err) != 0 ||
        cfs_scenario_set(&sc, start_z, err, sizeof err) != 0 ||
        cfs_run_params_load(&sc, &run, err, sizeof err) != 0)
      goto out;
  }
  if (run.vehicles != 1) {
    snprintf(err, sizeof err, "a Crazyflie is one vehicle: run.vehicles = %ld", run.vehicles);
    goto out;
  }
  if (run.action != CFS_ACTION_ATTITUDE) { /* its controller takes the CRTP set points */
    snprintf(err, sizeof err,
             "run.action = %s: cfsim-fakecf flies the set points it gets over CRTP (attitude)",
             cfs_action_level_names[run.action]);
    goto out;
  }
  f->profile = run.profile;
  cfs_service_start_position(&run, 0, f->start_pos_m);
  for (int k = 0; k < 3; k++)
    f->dev.hl_pos[k] = (float)f->start_pos_m[k];
  const int firmware = run.profile == CFS_PROFILE_CF2FIRMWARE;
  /* the white-box object's services; under cf2firmware the firmware task below stands in for
   * the estimator and the controller */
  static const char *const fw_roles[] = {"physics", "sensors"};
  const char *paper_roles[MAX_MODEL];
  int n_paper = cfs_object_roles(CFS_OBJECT_WHITEBOX, paper_roles, MAX_MODEL);
  if (n_paper > MAX_MODEL) {
    snprintf(err, sizeof err, "the white-box object has %d services, at most %d here", n_paper,
             MAX_MODEL);
    goto out;
  }
  const char *const *roles = firmware ? fw_roles : paper_roles;
  n_model = firmware ? 2 : n_paper;
  if (firmware) {
    fw_params_default(&f->fw);
    if (cfs_scenario_apply(&sc, &fw_controller_param_table, &f->fw.controller, err, sizeof err) ||
        cfs_scenario_apply(&sc, &fw_mahony_param_table, &f->fw.controller.mahony, err,
                           sizeof err) ||
        cfs_scenario_apply(&sc, &fw_position_param_table, &f->fw.position, err, sizeof err) ||
        cfs_scenario_apply(&sc, &fw_motor_param_table, &f->fw.plant, err, sizeof err) ||
        cfs_scenario_apply(&sc, &fw_sensors_param_table, &f->fw.sensors, err, sizeof err))
      goto out;
    if (fw_stabilizer_init(&f->fw, &f->stab) != 0) {
      snprintf(err, sizeof err,
               "fw_controller: the estimator, attitude and position rates must "
               "divide main_rate_hz");
      goto out;
    }
    bind_firmware_params(f);
  } else {
    fw_params_default(&f->fw); /* the paper's model has no battery: fw_motor's voltage */
    if (cfs_scenario_apply(&sc, &fw_motor_param_table, &f->fw.plant, err, sizeof err) != 0 ||
        bind_paper_params(f, &sc, err, sizeof err) != 0)
      goto out;
  }
  /* the power manager reports the battery from power-on (pm_stm32f4.c), not from the first
   * flight: a host connecting to a Crazyflie on the ground reads its voltage */
  f->dev.vars[CDV_PM_VBAT] = f->fw.plant.motor.battery_v;
  uint32_t rates[MAX_MODEL * CFS_MAX_TASKS];
  int n_rates = 0;
  for (int i = 0; i < n_model; i++, n_parts++) {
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
  cfs_participant *own_part = &parts[n_parts++];
  own_part->n_tasks = 1;
  own_part->self = f;
  if (firmware) {
    uint32_t main_hz;
    if (cfs_service_rate(f->fw.controller.main_rate_hz, "fw_controller.main_rate_hz", &main_hz, err,
                         sizeof err) != 0)
      goto out;
    snprintf(own_part->name, sizeof own_part->name, "firmware");
    snprintf(own_part->role, sizeof own_part->role, "firmware");
    own_part->tasks[0] = (cfs_task){.name = "stabilizer",
                                    .rate_hz = main_hz,
                                    .n_in = 2,
                                    .in = {{"state", "State", 0}, {"imu", "Imu", 0}},
                                    .n_out = 1,
                                    .out = {{"motors", "Motors", 0}},
                                    .step = firmware_step};
  } else {
    snprintf(own_part->name, sizeof own_part->name, "crtp-bridge");
    snprintf(own_part->role, sizeof own_part->role, "crtp-bridge");
    own_part->tasks[0] =
        (cfs_task){.name = "bridge",
                   .rate_hz = (uint32_t)cfs_base_rate(rates, n_rates),
                   .n_in = 3,
                   .in = {{"state", "State", 0}, {"attitude", "Attitude", 0}, {"imu", "Imu", 0}},
                   .n_out = 1,
                   .out = {{"setpoint", "Setpoint", 0}},
                   .step = bridge_step};
  }
  rc = CFS_EXIT_ERROR;
  if (gw_udp_parse(listen, &f->listen, err, sizeof err) != 0 ||
      (f->fd = gw_udp_bind(&f->listen, err, sizeof err)) < 0)
    goto out;
  if (mocap_arg) {
    gw_udp_addr to;
    if (gw_udp_parse(mocap_arg, &to, err, sizeof err) != 0 ||
        (f->mocap_fd = gw_udp_connect(&to, err, sizeof err)) < 0) {
      char why[sizeof err];
      snprintf(why, sizeof why, "--mocap %s: %s", mocap_arg, err);
      snprintf(err, sizeof err, "%s", why);
      goto out;
    }
  }
  if (events && !(f->events = fopen(events, "w"))) {
    snprintf(err, sizeof err, "--events %s: %s", events, strerror(errno));
    goto out;
  }
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGINT, &sa, NULL);
  fprintf(stderr, ME ": listening on %s: %s profile (%s), %d log variables, %d params\n",
          f->listen.text, firmware ? "cf2firmware" : "paper2022", sc.name[0] ? sc.name : "scenario",
          CDV_N_VARS, CDP_N_PARAMS);
  fprintf(stderr, ME ": the vehicle waits at (%g, %g, %g) m, %s\n", f->start_pos_m[0],
          f->start_pos_m[1], f->start_pos_m[2],
          firmware && f->fw.plant.floor ? "on the floor (fw_motor.floor)"
                                        : "frozen in the air until the host asks for thrust");
  cfs_run_params model_run = run;
  model_run.rows = (long)(max_seconds * (double)run.row_rate_hz);
  for (int flight = 1;; flight++) {
    cfs_lineup lineup;
    memset(&lineup, 0, sizeof lineup);
    cfs_fused_result res;
    int frc = cfs_exec_fused(parts, n_parts, &sc, &model_run, &lineup, NULL, &res, err, sizeof err);
    if (frc != 0 && !f->over) goto out;
    /* the flight is over: the link stays served a little, with the last values */
    f->over = 1;
    for (double end = cfs_now_s() + linger_s; cfs_now_s() < end && !got_signal;) {
      serve(f, 0.001);
      send_logs(f, cfs_now_s());
    }
    rc = got_signal ? 128 + got_signal : CFS_EXIT_OK;
    event(f, "end");
    const crtp_device_counts *dn = &f->dev.n;
    fprintf(stderr,
            ME ": flight over (%s): %" PRIu64 " packets, %" PRIu64 " setpoints, %" PRIu64
               " log data sent, malformed %" PRIu64 ", not answered by the firmware %" PRIu64
               ", thrust resumed after zero %" PRIu64
               ", setpoints with thrust after the stop %" PRIu64 " (flight %d)\n",
            f->why_over ? f->why_over : (got_signal ? "signal" : "time limit"), dn->packets,
            dn->setpoints, dn->log_sent, dn->malformed + f->n.malformed, dn->ignored,
            f->n.resumed_after_zero, f->n.after_stop_thrust, flight);
    if (f->n.unflyable)
      fprintf(stderr,
              ME ": %" PRIu64 " steps had a setpoint the paper2022 model cannot fly "
                 "(position or velocity control): motors off\n",
              f->n.unflyable);
    if (f->mocap_fd >= 0)
      fprintf(stderr, ME ": motion capture: %" PRIu64 " frames of the true pose sent to %s\n",
              f->mocap_sent, mocap_arg);
    if (f->dev.have_extpos)
      fprintf(stderr,
              ME ": external position: %" PRIu64 " firmware steps on it, %" PRIu64
                 " in flight with one received but not used (stabilizer.estimator = %g, the "
                 "firmware's Kalman filter is 2; or older than %g s)\n",
              f->n.extpos_steps, f->n.extpos_unused_steps,
              crtp_device_param_value(&f->dev, CDP_STAB_ESTIMATOR), CRTP_EXTPOS_FRESH_S);
    if (dn->controller_writes)
      fprintf(stderr,
              ME ": stabilizer.controller was set to a controller other than PID %" PRIu64
                 " times: the model flies PID\n",
              dn->controller_writes);
    fprintf(stderr,
            ME ": pacing: a model step ran %.3f ms after its wall-clock time (mean; max %.2f); "
               "log data sent %.3f ms after the model step it is of (mean; max %.2f)\n",
            age_mean_ms(&f->behind), 1e3 * f->behind.max_s, age_mean_ms(&f->log_age),
            1e3 * f->log_age.max_s);
    if (got_signal || (n_flights > 0 && flight >= n_flights)) break;
    /* powered on still: the vehicle is put back at its start, the model built afresh, and the
     * device (its params, clock, log blocks, commander) carries on; the next flight begins when
     * the host asks for thrust again */
    if (next_flight(f, parts, n_model, roles, &sc, &run, err, sizeof err) != 0) goto out;
  }
  err[0] = '\0';
out:
  if (err[0]) fprintf(stderr, ME ": %s\n", err);
  for (int i = 0; i < n_parts && i < n_model; i++)
    cfs_participant_destroy(&parts[i]);
  if (f->fd >= 0) close(f->fd);
  if (f->mocap_fd >= 0) close(f->mocap_fd);
  if (f->events) fclose(f->events);
  cfs_scenario_free(&sc);
  return rc;
}
