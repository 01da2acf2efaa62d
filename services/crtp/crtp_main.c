/* cfsim-crtp: the `object: crazyflie` participant. It stands in for the whole white-box object
 * (physics, controller, sensors, estimator) by flying a Crazyflie over CRTP (CRTP.md):
 *   - before it joins the run it connects: log and param TOCs, the gains (printed), log blocks
 *     of the pose and attitude created and started, first data of each; no answer within
 *     crtp.connect_timeout_s: it refuses to fly (exit 1, the reason on stderr);
 *   - one task at crtp.rate_hz (400 Hz: a setpoint of the 48 Hz trajectory is picked up within
 *     2.5 ms): the trajectory's Setpoint in, clamped to the firmware's limits (counted) and sent
 *     as a legacy RPYT setpoint at once when it differs from the last one sent; out the State
 *     and Attitude stamped one period ahead, made from the latest log data that arrived by the
 *     wall-clock time of that stamp (real time: the time-master paces the run, run.realtime = 1);
 *     with crtp.high_level = 1 the Setpoint's target and yaw go out as a high-level go_to
 *     instead, the Crazyflie's planner and position controller fly them, and no keep-alive is
 *     streamed (the high-level stop replaces zero thrust below);
 *   - a link thread streams the setpoint at crtp.stream_hz as the firmware's keep-alive (zero
 *     thrust until the first step: the thrust unlock), and zero thrust when the run's steps stop
 *     coming for crtp.watchdog_s; when the run ends (Stop, Abort, a signal) it streams zero
 *     thrust for crtp.zero_thrust_s, then the stop setpoint. No two packets go out closer than
 *     1 / crtp.max_send_hz: a new setpoint due sooner waits for that (in the link thread);
 *   - crtp.ext_pos = 1 or 2: the task also reads the `mocap` topic (services/mocap) and sends
 *     each new frame as the firmware's external position (port 6 ch 0) or pose (ch 1, type 8),
 *     after selecting the Kalman estimator at connect (stabilizer.estimator = 2, then
 *     kalman.resetEstimation = 1), the path of a ground station with a motion-capture system;
 *     setpoints go first, a frame takes the next gap, and the keep-alive period counts
 *     setpoints only. */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "attitude_math.h"
#include "cfs_build.h"
#include "cfs_cli.h"
#include "cfs_participant.h"
#include "cfs_services.h"
#include "cfs_time.h"
#include "cfs_units.h"
#include "cfsim.h"
#include "crtp.h"
#include "crtp_link.h"
#include "crtp_params.h"
#include "crtp_session.h"

#define ME "cfsim-crtp"
#define STOP_COPIES 3 /* the stop setpoint is sent this often, 10 ms apart (UDP may drop one) */

typedef struct {
  uint64_t steps, clamped_steps, clamped_fields, yaw_ignored, watchdog_trips, late_steps;
  uint64_t hl_replies, hl_refused;           /* high-level answers; those with a non-zero result */
  uint64_t mocap_frames, mocap_sent;         /* new mocap frames; sent as port 6 (under mu) */
  uint8_t hl_refused_cmd, hl_refused_result; /* the last refusal */
  uint64_t sent, sent_new, sent_deferred;    /* all packets; new setpoints at once; after a wait */
  double behind_max_s, behind_max_at_s;      /* and the simulated time of that step */
} crtp_counts;

/* How old what crosses the link is: a mean and a maximum, s. */
typedef struct {
  double sum_s, max_s;
  uint64_t n;
} crtp_age;

static void age_add(crtp_age *a, double age_s) {
  a->sum_s += age_s;
  if (age_s > a->max_s) a->max_s = age_s;
  a->n++;
}
static double age_mean_ms(const crtp_age *a) {
  return a->n ? 1e3 * a->sum_s / (double)a->n : 0;
}

typedef struct {
  crtp_params p;
  crtp_rpyt_limits limits;
  double stream_period_s, min_gap_s; /* keep-alive period; least time between two packets */
  crtp_link link;
  crtp_session session; /* the link thread's once connected */
  pthread_t thread;
  int thread_started;
  pthread_mutex_t mu; /* held around every send, so the two threads' packets keep the rules */
  int high_level;     /* crtp.high_level: go_to from the Setpoint's target, no keep-alive stream */
  int ext_pos;        /* crtp.ext_pos: 0, 1 position, 2 pose from the `mocap` topic */
  crtp_packet safe;   /* motors off: zero thrust (legacy), or the high-level stop */
  /* step -> link thread, under mu */
  crtp_packet cmd;
  int cmd_pending, flying; /* cmd_pending: a new setpoint not sent yet (min gap) */
  crtp_packet loc;         /* the latest mocap frame as port 6, and not sent yet */
  int loc_pending;
  double cmd_wall, cmd_stamp_wall; /* when the step gave it; wall time of its Setpoint's stamp */
  /* the link thread's, under mu: the step sends nothing once ending */
  int ending;
  crtp_packet last_sent; /* the last setpoint (or stop) sent */
  double last_send_wall; /* of any packet: the min gap */
  double last_sp_wall;   /* of the last setpoint: the keep-alive period */
  crtp_age setpoint_age; /* a new setpoint sent, from the wall time of its Setpoint's stamp */
  /* link thread -> step, under mu */
  crtp_pose pose;
  double pose_wall, position_wall; /* arrival of the latest log data, of the position block */
  atomic_int end;
  /* the step's own */
  int started;
  double t0_wall;
  crtp_age pose_age; /* position block at the stamp it is published with */
  crtp_age pickup;   /* a new Setpoint's stamp to the step that takes it, simulated time */
  int64_t last_sp_tick, last_mocap_tick;
  crtp_counts n; /* watchdog_trips and sent* under mu */
} crtp_object;

static volatile sig_atomic_t got_signal;
static void on_signal(int sig) {
  got_signal = sig;
}

static int same_packet(const crtp_packet *a, const crtp_packet *b) {
  return a->port == b->port && a->channel == b->channel && a->len == b->len &&
         memcmp(a->data, b->data, a->len) == 0;
}

/* Under mu. A refused or failed send is a lost packet: the stream goes on, the next may pass. */
static void send_locked(crtp_object *o, const crtp_packet *pk, double now) {
  o->last_send_wall = now;
  if (pk->port != CRTP_PORT_LOCALIZATION) { /* a setpoint: the stream's and the watchdog's */
    o->last_sent = *pk;
    o->last_sp_wall = now;
  }
  if (o->link.send(&o->link, pk) == 0) o->n.sent++;
}

/* Under mu: the latest mocap frame goes out unless the last packet was too recent (a new
 * setpoint goes first). */
static void send_loc_locked(crtp_object *o, double now) {
  if (!o->loc_pending || o->ending || o->cmd_pending || now - o->last_send_wall < o->min_gap_s)
    return;
  send_locked(o, &o->loc, now);
  o->n.mocap_sent++;
  o->loc_pending = 0;
}

/* Under mu: an answer of the high-level commander, counted (a refusal is kept for the end). */
static void take_hl_reply(crtp_object *o, const crtp_packet *pk) {
  crtp_hl_reply r;
  if (crtp_hl_reply_parse(pk, &r) != 0) return;
  o->n.hl_replies++;
  if (r.result != 0) {
    o->n.hl_refused++;
    o->n.hl_refused_cmd = r.cmd;
    o->n.hl_refused_result = r.result;
  }
}

/* Under mu: the step's setpoint goes out now unless the last packet was too recent. */
static void send_new_locked(crtp_object *o, double now) {
  if (o->ending || now - o->last_send_wall < o->min_gap_s) return;
  send_locked(o, &o->cmd, now);
  age_add(&o->setpoint_age, now - o->cmd_stamp_wall);
  o->cmd_pending = 0;
}

static void *link_thread(void *arg) {
  crtp_object *o = arg;
  double end_start = 0;
  int tripped = 0, zero_due = 0;
  crtp_packet pk;
  for (;;) {
    int got = o->link.recv(&o->link, &pk, 0.001);
    double now = cfs_now_s();
    pthread_mutex_lock(&o->mu);
    if (got == 1 && crtp_session_take(&o->session, &pk) == 1) {
      o->pose = o->session.pose;
      o->pose_wall = now;
      if (pk.len >= 1 && pk.data[0] == 0) o->position_wall = now;
    } else if (got == 1) {
      take_hl_reply(o, &pk);
    }
    if (!o->ending && (got_signal || atomic_load(&o->end))) {
      o->ending = 1;
      o->cmd_pending = 0;
      end_start = now;
      zero_due = 1; /* zero thrust as soon as the gap allows, not at the next keep-alive */
    }
    if (o->ending && now - end_start >= o->p.zero_thrust_s) {
      pthread_mutex_unlock(&o->mu);
      break;
    }
    const crtp_packet *sp = &o->safe;
    /* the high-level commander flies between go_tos: no stream, only the stop when needed */
    int keep_alive = !o->high_level || o->ending || tripped;
    if (!o->ending && o->flying) {
      if (now - o->cmd_wall > o->p.watchdog_s) {
        if (!tripped) { /* the run stopped stepping: zero thrust */
          o->n.watchdog_trips++;
          zero_due = 1;
        }
        tripped = 1;
        o->cmd_pending = 0;
      } else {
        tripped = 0;
        sp = &o->cmd;
      }
    }
    if (o->high_level && !o->flying) keep_alive = 0; /* nothing to stop before the flight */
    double since = now - o->last_send_wall, since_sp = now - o->last_sp_wall;
    if (o->cmd_pending) {
      if (since >= o->min_gap_s) o->n.sent_deferred++;
      send_new_locked(o, now);
    } else if (since >= o->min_gap_s &&
               ((keep_alive && since_sp >= o->stream_period_s) || zero_due)) {
      send_locked(o, sp, now); /* the keep-alive, or the first zero thrust (high-level stop) */
      zero_due = 0;
    } else {
      send_loc_locked(o, now);
    }
    pthread_mutex_unlock(&o->mu);
  }
  crtp_stop_encode(&pk);
  for (int i = 0; i < STOP_COPIES; i++) {
    pthread_mutex_lock(&o->mu);
    if (o->link.send(&o->link, &pk) == 0) o->n.sent++;
    pthread_mutex_unlock(&o->mu);
    struct timespec ts = {0, 10 * 1000 * 1000};
    nanosleep(&ts, NULL);
  }
  int sig = got_signal;
  if (sig) { /* the run was interrupted: die of the signal, now that the Crazyflie is stopped */
    fprintf(stderr, ME ": signal %d: zero thrust and stop sent to %s\n", sig, o->link.uri);
    signal(sig, SIG_DFL);
    raise(sig);
  }
  return NULL;
}

/* State and Attitude from the log variables: the pose and the Crazyflie's quaternion (State),
 * its Euler estimate (Attitude), the gyro (body, legacy pitch) turned to the world frame. */
static void fill_outputs(const crtp_pose *pose, cfsim_State *st, cfsim_Attitude *att) {
  const double *v = pose->v;
  double q[4] = {v[CRTP_V_QX], v[CRTP_V_QY], v[CRTP_V_QZ], v[CRTP_V_QW]};
  double norm = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(norm > 1e-6)) {
    q[0] = q[1] = q[2] = 0;
    q[3] = norm = 1;
  }
  for (int k = 0; k < 4; k++)
    st->quat_xyzw[k] = q[k] / norm;
  for (int k = 0; k < 3; k++) {
    st->pos_m[k] = v[CRTP_V_X + k];
    st->vel_ms[k] = v[CRTP_V_VX + k];
    att->rpy_deg[k] = v[CRTP_V_ROLL + k];
  }
  quat_to_crazyflie_deg(st->quat_xyzw, st->rpy_deg);
  const double body_rads[3] = {v[CRTP_V_RROLL], -v[CRTP_V_RPITCH], v[CRTP_V_RYAW]};
  quat_rotate(st->quat_xyzw, body_rads, st->omega_rads);
}

static int fresh_pose(crtp_object *o, crtp_pose *pose, int64_t tick, char *err, size_t errlen) {
  pthread_mutex_lock(&o->mu);
  *pose = o->pose;
  double age = cfs_now_s() - o->pose_wall;
  pthread_mutex_unlock(&o->mu);
  if (age > o->p.data_timeout_s) {
    snprintf(err, errlen, "the Crazyflie at %s sent no log data for %.2f s (tick %" PRId64 ")",
             o->link.uri, age, tick);
    return -1;
  }
  return 0;
}

static int crazyflie_initial(void *self, const cfs_step_ctx *ctx, const void *const *in,
                             void *const *out, char *err, size_t errlen) {
  (void)in;
  crtp_pose pose;
  if (fresh_pose(self, &pose, ctx->tick, err, errlen) != 0) return -1;
  fill_outputs(&pose, out[0], out[1]);
  return 0;
}

static int crazyflie_step(void *self, const cfs_step_ctx *ctx, const void *const *in,
                          void *const *out, char *err, size_t errlen) {
  crtp_object *o = self;
  const cfsim_Setpoint *sp = in[0];
  double now = cfs_now_s(), sim_s = (double)ctx->index * ctx->dt_s;
  if (!o->started) {
    o->started = 1;
    o->t0_wall = now - sim_s;
  }
  double behind = now - (o->t0_wall + sim_s);
  if (behind > o->n.behind_max_s) {
    o->n.behind_max_s = behind;
    o->n.behind_max_at_s = sim_s;
  }
  crtp_packet cmd;
  o->n.steps++;
  if (o->high_level) { /* the target point and yaw: the Crazyflie's planner flies there */
    crtp_hl_go_to g = {0, 0, 0, {0, 0, 0}, 0, (float)o->p.hl_go_to_s};
    for (int k = 0; k < 3; k++)
      g.pos_m[k] = (float)sp->target_pos_m[k];
    g.yaw_rad = (float)(sp->rpy_deg[2] * CFS_DEG_TO_RAD);
    crtp_hl_go_to_encode(&cmd, &g);
  } else {
    /* the legacy packet's yaw is a rate in the firmware's default mode: the heading is held */
    crtp_rpyt rpyt;
    int changed =
        crtp_rpyt_make(&o->limits, sp->rpy_deg[0], sp->rpy_deg[1], 0.0, sp->thrust_pwm, &rpyt);
    if (changed) {
      o->n.clamped_steps++;
      o->n.clamped_fields += (uint64_t)changed;
    }
    if (fabs(sp->rpy_deg[2]) > 0.1) o->n.yaw_ignored++;
    crtp_rpyt_encode(&cmd, &rpyt);
  }
  /* wall time of the Setpoint's stamp: for the age of what is sent (s per base tick from the
   * task's own period; unknown at tick 0) */
  double tick_s = ctx->tick > 0 ? ctx->dt_s * (double)ctx->index / (double)ctx->tick : 0;
  double stamp_of_sp = tick_s > 0 ? o->t0_wall + (double)sp->tick * tick_s : now;
  if (tick_s > 0 && sp->tick != o->last_sp_tick) /* a new Setpoint: how long it waited */
    age_add(&o->pickup, (double)(ctx->tick - sp->tick) * tick_s);
  o->last_sp_tick = sp->tick;
  const cfsim_State *frame = o->ext_pos ? in[1] : NULL;
  crtp_packet loc;
  const int new_frame = frame && frame->tick != o->last_mocap_tick;
  if (new_frame) { /* a new motion-capture frame: the Crazyflie's external position or pose */
    o->last_mocap_tick = frame->tick;
    float pos[3], quat[4];
    for (int k = 0; k < 4; k++) {
      if (k < 3) pos[k] = (float)frame->pos_m[k];
      quat[k] = (float)frame->quat_xyzw[k];
    }
    if (o->ext_pos == 2)
      crtp_ext_pose_encode(&loc, pos, quat);
    else
      crtp_ext_position_encode(&loc, pos);
  }
  pthread_mutex_lock(&o->mu);
  if (new_frame) {
    o->loc = loc;
    o->loc_pending = 1;
    o->n.mocap_frames++;
  }
  o->cmd = cmd;
  o->cmd_wall = now;
  o->flying = 1;
  if (!same_packet(&cmd, &o->last_sent)) { /* a new setpoint: on the link now, not at the stream */
    o->cmd_pending = 1;
    o->cmd_stamp_wall = stamp_of_sp;
    if (!o->ending && now - o->last_send_wall >= o->min_gap_s) o->n.sent_new++;
    send_new_locked(o, now);
  }
  send_loc_locked(o, now); /* after a new setpoint, the link thread sends it at the gap */
  pthread_mutex_unlock(&o->mu);
  /* the outputs are stamped one period ahead: what has arrived by the wall-clock time of that
   * stamp is the pose at it */
  double stamp_wall = o->t0_wall + (double)(ctx->index + 1) * ctx->dt_s;
  if (cfs_now_s() > stamp_wall)
    o->n.late_steps++;
  else
    cfs_sleep_until(stamp_wall);
  crtp_pose pose;
  if (fresh_pose(o, &pose, ctx->tick, err, errlen) != 0) return -1;
  pthread_mutex_lock(&o->mu);
  double position_wall = o->position_wall;
  pthread_mutex_unlock(&o->mu);
  age_add(&o->pose_age, stamp_wall - position_wall);
  fill_outputs(&pose, out[0], out[1]);
  return 0;
}

static void print_counts(crtp_object *o, const char *name) {
  pthread_mutex_lock(&o->mu);
  crtp_counts n = o->n;
  crtp_session s = o->session;
  crtp_age sp_age = o->setpoint_age;
  pthread_mutex_unlock(&o->mu);
  fprintf(stderr,
          ME " (%s -> %s): %" PRIu64 " steps, %" PRIu64 " packets sent (%" PRIu64
             " new setpoints at once, %" PRIu64 " after the %.1f ms gap)"
             "; setpoints clamped %" PRIu64 " (%" PRIu64
             " fields), yaw set points not sent %" PRIu64 ", watchdog zero-thrust %" PRIu64
             "; log data %" PRIu64 " (bad %" PRIu64 "), other packets %" PRIu64
             ", malformed %lu; steps late %" PRIu64
             ", behind the wall clock at most %.1f ms (at %.3f s); high-level answers %" PRIu64
             " (refused %" PRIu64 ", the last: command %u result %u); mocap frames %" PRIu64
             " (sent as port 6 %" PRIu64 ")\n",
          name, o->link.uri, n.steps, n.sent, n.sent_new, n.sent_deferred, 1e3 * o->min_gap_s,
          n.clamped_steps, n.clamped_fields, n.yaw_ignored, n.watchdog_trips, s.pose.packets,
          s.bad_data, s.other_packets, o->link.malformed, n.late_steps, 1e3 * n.behind_max_s,
          n.behind_max_at_s, n.hl_replies, n.hl_refused, n.hl_refused_cmd, n.hl_refused_result,
          n.mocap_frames, n.mocap_sent);
  /* where the loop's delay is: the Crazyflie's log period, the task's grid, the link */
  fprintf(stderr,
          ME
          " (%s): latency: position log data %.2f ms old at the stamp it is published with "
          "(mean; max %.2f); a new Setpoint taken %.2f ms after its stamp (simulated; max %.2f); "
          "a new setpoint sent %.2f ms after its stamp's wall time (mean; max %.2f)\n",
          name, age_mean_ms(&o->pose_age), 1e3 * o->pose_age.max_s, age_mean_ms(&o->pickup),
          1e3 * o->pickup.max_s, age_mean_ms(&sp_age), 1e3 * sp_age.max_s);
}

int main(int argc, char **argv) {
  const char *name = "crazyflie";
  const cfs_cli_option own[] = {{"name", 1, &name}};
  const cfs_cli cli = {
      ME,
      "--scenario NAME|FILE [--set key=value]... [--name NAME]\n"
      "  The `object: crazyflie` participant: flies the Crazyflie at run.crazyflie_uri over\n"
      "  CRTP (services/crtp/CRTP.md) in real time, in place of the white-box object.\n",
      own, 1, 0};
  cfs_scenario sc;
  int parsed = cfs_cli_parse(&cli, argc, argv, &sc, NULL);
  if (parsed >= 0) return parsed;
  char err[1024];
  static crtp_object obj; /* one per process; static keeps the large session off the stack */
  crtp_object *o = &obj;
  cfs_run_params run;
  int rc = CFS_EXIT_USAGE;
  o->link.fd = -1;
  pthread_mutex_init(&o->mu, NULL);
  if (cfs_run_params_load(&sc, &run, err, sizeof err) != 0 ||
      cfs_scenario_apply(&sc, &crtp_param_table, &o->p, err, sizeof err) != 0)
    goto fail;
  uint32_t rate;
  if (cfs_service_rate(o->p.rate_hz, "crtp.rate_hz", &rate, err, sizeof err) != 0) goto fail;
  if (run.vehicles != 1 || run.realtime != 1.0) {
    snprintf(err, sizeof err,
             "object crazyflie flies one vehicle on the wall clock: needs run.vehicles = 1 and "
             "run.realtime = 1 (got %ld and %g)",
             run.vehicles, run.realtime);
    goto fail;
  }
  if (!(o->p.stream_hz > 0) || !(o->p.max_send_hz >= o->p.stream_hz)) {
    snprintf(err, sizeof err,
             "crtp.stream_hz must be positive and at most crtp.max_send_hz (got %g and %g)",
             o->p.stream_hz, o->p.max_send_hz);
    goto fail;
  }
  if (o->p.high_level != 0 && o->p.high_level != 1) {
    snprintf(err, sizeof err, "crtp.high_level must be 0 (legacy RPYT) or 1 (go_to), got %g",
             o->p.high_level);
    goto fail;
  }
  o->high_level = o->p.high_level == 1;
  if (o->p.ext_pos != 0 && o->p.ext_pos != 1 && o->p.ext_pos != 2) {
    snprintf(err, sizeof err,
             "crtp.ext_pos must be 0 (none), 1 (external position) or 2 (external pose), got %g",
             o->p.ext_pos);
    goto fail;
  }
  o->ext_pos = (int)o->p.ext_pos;
  o->last_mocap_tick = -1;
  if (o->high_level) {
    crtp_hl_stop_encode(&o->safe, 0);
  } else {
    const crtp_rpyt zero = {0, 0, 0, 0};
    crtp_rpyt_encode(&o->safe, &zero);
  }
  o->stream_period_s = 1.0 / o->p.stream_hz;
  o->min_gap_s = 1.0 / o->p.max_send_hz;
  o->limits = (crtp_rpyt_limits){o->p.max_tilt_deg, o->p.max_yaw_rate_dps, o->p.thrust_max};
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sa.sa_flags = SA_RESTART;
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGHUP, &sa, NULL);
  rc = CFS_EXIT_ERROR;
  if (crtp_link_open(run.crazyflie_uri, &o->link, err, sizeof err) != 0) goto fail;
  if (crtp_session_connect(&o->session, &o->link, o->p.connect_timeout_s,
                           (unsigned)lrint(o->p.log_period_ms), err, sizeof err) != 0) {
    char why[sizeof err];
    snprintf(why, sizeof why, "refusing to fly: %s", err);
    snprintf(err, sizeof err, "%s", why);
    goto fail;
  }
  fprintf(stderr,
          ME " (%s): connected to %s: log TOC %d variables logged (of %u, CRC 0x%08x), param "
             "TOC %u (CRC 0x%08x); %d log blocks at %g ms\n",
          name, o->link.uri, CRTP_N_VARS, o->session.log_toc.count, o->session.log_toc.crc,
          o->session.param_toc.count, o->session.param_toc.crc, CRTP_N_BLOCKS, o->p.log_period_ms);
  if (o->ext_pos && crtp_session_select_kalman(&o->session, err, sizeof err) != 0) {
    char why[sizeof err];
    snprintf(why, sizeof why, "refusing to fly on external positions: %s", err);
    snprintf(err, sizeof err, "%s", why);
    goto fail;
  }
  if (o->ext_pos)
    fprintf(stderr,
            ME
            " (%s): stabilizer.estimator = 2 (Kalman), reset: each new `mocap` frame goes to the "
            "Crazyflie as its external %s (port 6 channel %d)\n",
            name, o->ext_pos == 2 ? "pose" : "position",
            o->ext_pos == 2 ? CRTP_LOC_GENERIC : CRTP_LOC_EXT_POSITION);
  for (int i = 0; i < o->session.n_gains; i++)
    fprintf(stderr, ME " (%s): gain %s = %.9g\n", name, o->session.gain_name[i],
            o->session.gain[i]);
  o->pose = o->session.pose;
  o->pose_wall = o->position_wall = cfs_now_s();
  if (got_signal) {
    snprintf(err, sizeof err, "interrupted while connecting (signal %d)", (int)got_signal);
    rc = 128 + got_signal;
    goto fail;
  }
  if (pthread_create(&o->thread, NULL, link_thread, o) != 0) {
    snprintf(err, sizeof err, "cannot start the link thread");
    goto fail;
  }
  o->thread_started = 1;
  cfs_participant p;
  memset(&p, 0, sizeof p);
  snprintf(p.name, sizeof p.name, "%s", name);
  snprintf(p.role, sizeof p.role, "crazyflie");
  p.n_tasks = 1;
  p.tasks[0] = (cfs_task){.name = "crtp",
                          .rate_hz = rate,
                          .n_in = o->ext_pos ? 2 : 1,
                          .in = {{"setpoint", "Setpoint", 0}, {"mocap", "State", 0}},
                          .n_out = 2,
                          .out = {{"state", "State", 1}, {"attitude", "Attitude", 1}},
                          .step = crazyflie_step,
                          .initial = crazyflie_initial};
  p.self = o;
  run.exec = CFS_EXEC_WAITSET; /* a step sleeps to its stamp: not in DDS's receive thread */
  uint64_t digest = cfs_scenario_digest(&sc);
  cfs_scenario_free(&sc);
  rc = cfs_exec_dds(&p, &run, digest, CFS_TYPE_HASH, NULL);
  atomic_store(&o->end, 1);
  pthread_join(o->thread, NULL);
  print_counts(o, name);
  o->link.close(&o->link);
  return rc;
fail:
  fprintf(stderr, ME " (%s): %s\n", name, err);
  if (o->thread_started) {
    atomic_store(&o->end, 1);
    pthread_join(o->thread, NULL);
  }
  if (o->link.close) o->link.close(&o->link);
  cfs_scenario_free(&sc);
  return rc;
}
