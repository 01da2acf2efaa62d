/* cfsim-crtp: the `object: crazyflie` participant. It stands in for the whole white-box object
 * (physics, controller, sensors, estimator) by flying a Crazyflie over CRTP (CRTP.md):
 *   - before it joins the run it connects: log and param TOCs, the gains (printed), log blocks
 *     of the pose and attitude created and started, first data of each; no answer within
 *     crtp.connect_timeout_s: it refuses to fly (exit 1, the reason on stderr);
 *   - one task at crtp.rate_hz: the trajectory's Setpoint in, sent as a legacy RPYT setpoint
 *     (clamped to the firmware's limits and counted); out the State and Attitude stamped one
 *     period ahead, made from the latest log data that arrived by the wall-clock time of that
 *     stamp (real time: the time-master paces the run, run.realtime = 1);
 *   - a link thread streams the setpoint at crtp.rate_hz (zero thrust until the first step: the
 *     thrust unlock), and zero thrust when the run's steps stop coming for crtp.watchdog_s; when
 *     the run ends (Stop, Abort, a signal) it streams zero thrust for crtp.zero_thrust_s, then
 *     the stop setpoint. */
#include <errno.h>
#include <getopt.h>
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
#include "cfs_participant.h"
#include "cfs_services.h"
#include "cfs_time.h"
#include "cfsim.h"
#include "crtp.h"
#include "crtp_link.h"
#include "crtp_params.h"
#include "crtp_session.h"

#define ME "cfsim-crtp"
#define STOP_COPIES 3 /* the stop setpoint is sent this often, 10 ms apart (UDP may drop one) */

typedef struct {
  uint64_t steps, clamped_steps, clamped_fields, yaw_ignored, watchdog_trips, sent, late_steps;
  double behind_max_s;
} crtp_counts;

typedef struct {
  crtp_params p;
  crtp_rpyt_limits limits;
  crtp_link link;
  crtp_session session; /* the link thread's once connected */
  pthread_t thread;
  int thread_started;
  pthread_mutex_t mu;
  /* step -> link thread, under mu */
  crtp_rpyt cmd;
  int cmd_new, flying;
  double cmd_wall;
  /* link thread -> step, under mu */
  crtp_pose pose;
  double pose_wall;
  atomic_int end;
  /* the step's own */
  int started;
  double t0_wall;
  crtp_counts n; /* watchdog_trips and sent are the link thread's (under mu) */
} crtp_object;

static volatile sig_atomic_t got_signal;
static void on_signal(int sig) {
  got_signal = sig;
}

static void send_or_count(crtp_object *o, const crtp_packet *pk) {
  /* a refused or failed send is a lost packet: the stream goes on, the next one may pass */
  if (o->link.send(&o->link, pk) == 0) {
    pthread_mutex_lock(&o->mu);
    o->n.sent++;
    pthread_mutex_unlock(&o->mu);
  }
}

static void *link_thread(void *arg) {
  crtp_object *o = arg;
  const double period_s = 1.0 / o->p.rate_hz;
  const crtp_rpyt zero = {0, 0, 0, 0};
  double next_send = 0, end_start = 0;
  int ending = 0, tripped = 0;
  crtp_packet pk;
  for (;;) {
    int got = o->link.recv(&o->link, &pk, 0.001);
    double now = cfs_now_s();
    pthread_mutex_lock(&o->mu);
    if (got == 1 && crtp_session_take(&o->session, &pk) == 1) {
      o->pose = o->session.pose;
      o->pose_wall = now;
    }
    if (!ending && (got_signal || atomic_load(&o->end))) {
      ending = 1;
      end_start = now;
    }
    crtp_rpyt sp = zero;
    int send_now = 0;
    if (!ending && o->flying) {
      if (now - o->cmd_wall > o->p.watchdog_s) {
        if (!tripped) o->n.watchdog_trips++; /* the run stopped stepping: zero thrust */
        tripped = 1;
      } else {
        tripped = 0;
        sp = o->cmd;
      }
      send_now = o->cmd_new;
      o->cmd_new = 0;
    }
    pthread_mutex_unlock(&o->mu);
    if (ending && now - end_start >= o->p.zero_thrust_s) break;
    if (send_now || now >= next_send) {
      crtp_rpyt_encode(&pk, ending ? &zero : &sp);
      send_or_count(o, &pk);
      next_send = now + period_s;
    }
  }
  crtp_stop_encode(&pk);
  for (int i = 0; i < STOP_COPIES; i++) {
    send_or_count(o, &pk);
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

static void sleep_until(double t) {
  double d;
  while ((d = t - cfs_now_s()) > 0) {
    struct timespec ts = {(time_t)d, (long)((d - (double)(time_t)d) * 1e9)};
    nanosleep(&ts, NULL);
  }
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
  if (behind > o->n.behind_max_s) o->n.behind_max_s = behind;
  /* the legacy packet's yaw is a rate in the firmware's default mode: the heading is held */
  crtp_rpyt cmd;
  int changed =
      crtp_rpyt_make(&o->limits, sp->rpy_deg[0], sp->rpy_deg[1], 0.0, sp->thrust_pwm, &cmd);
  o->n.steps++;
  if (changed) {
    o->n.clamped_steps++;
    o->n.clamped_fields += (uint64_t)changed;
  }
  if (fabs(sp->rpy_deg[2]) > 0.1) o->n.yaw_ignored++;
  pthread_mutex_lock(&o->mu);
  o->cmd = cmd;
  o->cmd_new = 1;
  o->cmd_wall = now;
  o->flying = 1;
  pthread_mutex_unlock(&o->mu);
  /* the outputs are stamped one period ahead: what has arrived by the wall-clock time of that
   * stamp is the pose at it */
  double stamp_wall = o->t0_wall + (double)(ctx->index + 1) * ctx->dt_s;
  if (cfs_now_s() > stamp_wall)
    o->n.late_steps++;
  else
    sleep_until(stamp_wall);
  crtp_pose pose;
  if (fresh_pose(o, &pose, ctx->tick, err, errlen) != 0) return -1;
  fill_outputs(&pose, out[0], out[1]);
  return 0;
}

static void print_counts(crtp_object *o, const char *name) {
  pthread_mutex_lock(&o->mu);
  crtp_counts n = o->n;
  crtp_session s = o->session;
  pthread_mutex_unlock(&o->mu);
  fprintf(stderr,
          ME " (%s -> %s): %" PRIu64 " steps, %" PRIu64 " packets sent; setpoints clamped %" PRIu64
             " (%" PRIu64 " fields), yaw set points not sent %" PRIu64
             ", watchdog zero-thrust %" PRIu64 "; log data %" PRIu64 " (bad %" PRIu64
             "), other packets %" PRIu64 ", malformed %lu; steps late %" PRIu64
             ", behind the wall clock at most %.1f ms\n",
          name, o->link.uri, n.steps, n.sent, n.clamped_steps, n.clamped_fields, n.yaw_ignored,
          n.watchdog_trips, s.pose.packets, s.bad_data, s.other_packets, o->link.malformed,
          n.late_steps, 1e3 * n.behind_max_s);
}

static void usage(void) {
  fprintf(stderr,
          "usage: " ME " --scenario NAME|FILE [--set key=value]... [--name NAME]\n"
          "  The `object: crazyflie` participant: flies the Crazyflie at run.crazyflie_uri over\n"
          "  CRTP (services/crtp/CRTP.md) in real time, in place of the white-box object.\n");
}

int main(int argc, char **argv) {
  const char *scenario = NULL, *name = "crazyflie", *sets[64];
  int n_sets = 0, c;
  static const struct option opts[] = {{"scenario", required_argument, 0, 's'},
                                       {"set", required_argument, 0, 'S'},
                                       {"name", required_argument, 0, 'n'},
                                       {"help", no_argument, 0, 'h'},
                                       {0, 0, 0, 0}};
  while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
    if (c == 's')
      scenario = optarg;
    else if (c == 'n')
      name = optarg;
    else if (c == 'S' && n_sets < 64)
      sets[n_sets++] = optarg;
    else {
      usage();
      return c == 'h' ? CFS_EXIT_OK : CFS_EXIT_USAGE;
    }
  }
  if (!scenario || optind != argc) {
    usage();
    return CFS_EXIT_USAGE;
  }
  char err[1024];
  cfs_scenario sc;
  if (cfs_scenario_load(&sc, scenario, err, sizeof err) != 0) {
    fprintf(stderr, ME " (%s): %s\n", name, err);
    return CFS_EXIT_USAGE;
  }
  static crtp_object obj; /* one per process; static keeps the large session off the stack */
  crtp_object *o = &obj;
  cfs_run_params run;
  int rc = CFS_EXIT_USAGE;
  o->link.fd = -1;
  pthread_mutex_init(&o->mu, NULL);
  for (int i = 0; i < n_sets; i++)
    if (cfs_scenario_set(&sc, sets[i], err, sizeof err) != 0) goto fail;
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
          ME " (%s): connected to %s: log TOC %u variables (CRC 0x%08x), param TOC %u (CRC "
             "0x%08x); %d log blocks at %g ms\n",
          name, o->link.uri, o->session.log_toc.count, o->session.log_toc.crc,
          o->session.param_toc.count, o->session.param_toc.crc, CRTP_N_BLOCKS, o->p.log_period_ms);
  for (int i = 0; i < o->session.n_gains; i++)
    fprintf(stderr, ME " (%s): gain %s = %.9g\n", name, o->session.gain_name[i],
            o->session.gain[i]);
  o->pose = o->session.pose;
  o->pose_wall = cfs_now_s();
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
                          .n_in = 1,
                          .in = {{"setpoint", "Setpoint", 0}},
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
