/* mocap_service: cfsim-mocap, a motion-capture system as a lockstep client (CFS_IN_NONE: a
 * scenario runs it by naming it under `clients:`), one task at mocap.rate_hz writing the
 * `mocap` topic (type State: pos_m and quat_xyzw are the frame, rpy_deg its Euler angles,
 * vel_ms and omega_rads 0: the system measures the pose). Frame k of the task is its step k.
 *   mocap.udp_port = 0: the truth, the run's `state`, seen through mocap_measure (offset,
 *     noise keyed by run.seed): deterministic, any process or order.
 *   mocap.udp_port = N: a real motion-capture system (or cfsim-fakecf --mocap, the plant of a
 *     stand-in Crazyflie) sends frames to 127.0.0.1:N (mocap.h); each step sleeps to its own
 *     wall-clock time (run.realtime = 1), then takes the latest frame that arrived, through
 *     mocap_measure too. No frame for mocap.frame_timeout_s fails the step, named. One vehicle.
 * `object: crazyflie` with crtp.ext_pos reads the topic and sends each new frame to the
 * Crazyflie as its external position or pose (services/crtp/CRTP.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "attitude_math.h"
#include "cfs_services.h"
#include "cfs_time.h"
#include "cfsim.h"
#include "gw_udp.h"
#include "mocap.h"

typedef struct {
  mocap_params p;
  uint64_t seed;
  /* the UDP source */
  int fd;
  char where[64];
  int have_frame, started;
  uint32_t frame;
  double frame_pos_m[3], frame_quat_xyzw[4], frame_wall, t0_wall;
  uint64_t frames, malformed, repeated_steps;
} mocap_data;

static void write_frame(const mocap_data *s, uint32_t vehicle, uint64_t k, const double pos_m[3],
                        const double quat_xyzw[4], cfsim_State *out) {
  memset(out->vel_ms, 0, sizeof out->vel_ms);
  memset(out->omega_rads, 0, sizeof out->omega_rads);
  mocap_measure(&s->p, s->seed, vehicle, k, pos_m, quat_xyzw, out->pos_m, out->quat_xyzw);
  quat_to_crazyflie_deg(out->quat_xyzw, out->rpy_deg);
}

static int truth_step(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                      char *err, size_t errlen) {
  (void)err, (void)errlen;
  const mocap_data *s = self;
  const cfsim_State *st = in[0];
  cfsim_State *m = out[0];
  for (int v = 0; v < ctx->n_vehicles; v++)
    write_frame(s, (uint32_t)v, (uint64_t)ctx->index, st[v].pos_m, st[v].quat_xyzw, &m[v]);
  return 0;
}

/* Every datagram waiting (the first waited for up to wait_s): the latest frame kept. */
static void take_frames(mocap_data *s, double wait_s) {
  uint8_t buf[64];
  for (;; wait_s = 0) {
    long n = gw_udp_recv(s->fd, buf, sizeof buf, wait_s, NULL);
    if (n == 0 || (n < 0 && n != GW_UDP_UNREADABLE)) return;
    uint32_t frame;
    double pos[3], quat[4];
    if (n < 0 || mocap_frame_decode(buf, (size_t)n, &frame, pos, quat) != 0) {
      s->malformed++;
      continue;
    }
    s->frames++;
    s->have_frame = 1;
    s->frame = frame;
    memcpy(s->frame_pos_m, pos, sizeof pos);
    memcpy(s->frame_quat_xyzw, quat, sizeof quat);
    s->frame_wall = cfs_now_s();
  }
}

static int udp_step(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                    char *err, size_t errlen) {
  (void)in;
  mocap_data *s = self;
  const double sim_s = (double)ctx->index * ctx->dt_s;
  if (!s->started) { /* the run's clock on the wall: from this first step */
    s->started = 1;
    s->t0_wall = cfs_now_s() - sim_s;
    take_frames(s, s->p.frame_timeout_s); /* the system may be a moment behind the run */
  }
  cfs_sleep_until(s->t0_wall + sim_s); /* a frame of this step's time, not of one still to come */
  const uint32_t before = s->frame;
  const int had = s->have_frame;
  take_frames(s, 0);
  const double age = cfs_now_s() - s->frame_wall;
  if (!s->have_frame || age > s->p.frame_timeout_s) {
    snprintf(err, errlen,
             s->have_frame ? "no motion-capture frame on %s for %.2f s (tick %lld)"
                           : "no motion-capture frame on %s yet (%.2f s; tick %lld)",
             s->where, s->have_frame ? age : s->p.frame_timeout_s, (long long)ctx->tick);
    return -1;
  }
  if (had && s->frame == before) s->repeated_steps++;
  write_frame(s, 0, (uint64_t)ctx->index, s->frame_pos_m, s->frame_quat_xyzw, out[0]);
  return 0;
}

static void mocap_destroy(void *self) {
  mocap_data *s = self;
  if (s->fd >= 0) {
    fprintf(stderr,
            "cfsim-mocap: %llu frames received on %s (%llu malformed), %llu steps with no new "
            "frame\n",
            (unsigned long long)s->frames, s->where, (unsigned long long)s->malformed,
            (unsigned long long)s->repeated_steps);
    close(s->fd);
  }
  free(s);
}

int mocap_service_create(cfs_participant *p, const cfs_scenario *sc, const cfs_run_params *run,
                         char *err, size_t errlen) {
  mocap_data *s = calloc(1, sizeof *s);
  if (!s) return cfs_service_oom(err, errlen);
  s->fd = -1;
  p->self = s;
  p->destroy = mocap_destroy;
  if (cfs_scenario_apply(sc, &mocap_param_table, &s->p, err, errlen) != 0) return -1;
  s->seed = (uint64_t)run->seed;
  uint32_t rate;
  if (cfs_service_rate(s->p.rate_hz, "mocap.rate_hz", &rate, err, errlen) != 0) return -1;
  const int udp = s->p.udp_port != 0;
  if (udp && s->p.udp_port != floor(s->p.udp_port)) {
    snprintf(err, errlen, "mocap.udp_port = %g: a port number (or 0: the run's State)",
             s->p.udp_port);
    return -1;
  }
  if (udp && (run->vehicles != 1 || run->realtime != 1.0)) {
    snprintf(err, errlen,
             "mocap.udp_port: the frames of a real system need run.vehicles = 1 and "
             "run.realtime = 1 (got %ld and %g)",
             run->vehicles, run->realtime);
    return -1;
  }
  p->n_tasks = 1;
  p->tasks[0] = (cfs_task){.name = "frame",
                           .rate_hz = rate,
                           .n_out = 1,
                           .out = {{"mocap", "State", 0}},
                           .step = udp ? udp_step : truth_step};
  if (!udp) {
    p->tasks[0].n_in = 1;
    p->tasks[0].in[0] = (cfs_port){"state", "State", 0};
    return 0;
  }
  snprintf(s->where, sizeof s->where, "udp://127.0.0.1:%d", (int)s->p.udp_port);
  if (p->tasks_only) return 0;
  gw_udp_addr local;
  if (gw_udp_parse(s->where, &local, err, errlen) != 0) return -1;
  if ((s->fd = gw_udp_bind(&local, err, errlen)) < 0) return -1;
  return 0;
}
