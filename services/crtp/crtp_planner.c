#include "crtp_planner.h"

#include <math.h>
#include <string.h>

#include "crtp.h"

#define GRAVITY_MS2 9.81f
#define PI_F 3.14159265358979323846f

float crtp_normalize_radians(float a) {
  /* into [-pi, pi) */
  return a - 2.0f * PI_F * floorf((a + PI_F) / (2.0f * PI_F));
}

static float shortest_signed_angle(float from, float to) {
  return crtp_normalize_radians(to - from);
}

static float polyval(const float c[CRTP_PP_SIZE], float t) {
  float x = 0.0f;
  for (int i = CRTP_PP_SIZE - 1; i >= 0; i--)
    x = x * t + c[i];
  return x;
}

static void polyder(float c[CRTP_PP_SIZE]) {
  for (int i = 1; i < CRTP_PP_SIZE; i++)
    c[i - 1] = (float)i * c[i];
  c[CRTP_PP_SIZE - 1] = 0.0f;
}

/* The unique degree-7 polynomial over [0, T] with the given position, velocity and acceleration
 * at both ends and zero jerk at both ends; T <= 0 holds the end state. */
static void poly7_no_jerk(float c[CRTP_PP_SIZE], float T, float x0, float v0, float a0, float x1,
                          float v1, float a1) {
  memset(c, 0, CRTP_PP_SIZE * sizeof c[0]);
  if (T <= 0.0f) {
    c[0] = x1;
    c[1] = v1;
    c[2] = a1 / 2.0f;
    return;
  }
  const float T2 = T * T, T4 = T2 * T2, T5 = T4 * T, T6 = T5 * T, T7 = T6 * T;
  c[0] = x0;
  c[1] = v0;
  c[2] = a0 / 2.0f;
  c[3] = 0.0f;
  c[4] = -(5.0f *
           (14.0f * x0 - 14.0f * x1 + 8.0f * T * v0 + 6.0f * T * v1 + 2.0f * T2 * a0 - T2 * a1)) /
         (2.0f * T4);
  c[5] = (84.0f * x0 - 84.0f * x1 + 45.0f * T * v0 + 39.0f * T * v1 + 10.0f * T2 * a0 -
          7.0f * T2 * a1) /
         T5;
  c[6] = -(140.0f * x0 - 140.0f * x1 + 72.0f * T * v0 + 68.0f * T * v1 + 15.0f * T2 * a0 -
           13.0f * T2 * a1) /
         (2.0f * T6);
  c[7] =
      (2.0f * (10.0f * x0 - 10.0f * x1 + 5.0f * T * v0 + 5.0f * T * v1 + T2 * a0 - T2 * a1)) / T7;
}

void crtp_piece(const crtp_piecewise *t, int i, crtp_poly4d *out) {
  if (!t->from_memory) {
    *out = t->planned;
    return;
  }
  const uint8_t *b = t->memory + (size_t)i * CRTP_POLY4D_BYTES;
  for (int d = 0; d < 4; d++)
    for (int k = 0; k < CRTP_PP_SIZE; k++)
      out->p[d][k] = crtp_get_f32(b + 4 * (d * CRTP_PP_SIZE + k));
  out->duration_s = crtp_get_f32(b + 4 * 4 * CRTP_PP_SIZE);
}

static float norm3(const float v[3]) {
  return sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}
static void cross3(const float a[3], const float b[3], float out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}
static float dot3(const float a[3], const float b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

crtp_traj_eval crtp_poly4d_eval(const crtp_poly4d *p, float t) {
  crtp_traj_eval ev;
  memset(&ev, 0, sizeof ev);
  float d[4][CRTP_PP_SIZE];
  memcpy(d, p->p, sizeof d);
  for (int k = 0; k < 3; k++)
    ev.pos[k] = polyval(d[k], t);
  ev.yaw = polyval(d[3], t);
  for (int k = 0; k < 4; k++)
    polyder(d[k]);
  for (int k = 0; k < 3; k++)
    ev.vel[k] = polyval(d[k], t);
  const float dyaw = polyval(d[3], t);
  for (int k = 0; k < 3; k++)
    polyder(d[k]);
  for (int k = 0; k < 3; k++)
    ev.acc[k] = polyval(d[k], t);
  for (int k = 0; k < 3; k++)
    polyder(d[k]);
  for (int k = 0; k < 3; k++)
    ev.jerk[k] = polyval(d[k], t);
  /* body rates from differential flatness: thrust along acc + g, heading from the yaw */
  const float thrust[3] = {ev.acc[0], ev.acc[1], ev.acc[2] + GRAVITY_MS2};
  const float tn = norm3(thrust);
  const float z_body[3] = {thrust[0] / tn, thrust[1] / tn, thrust[2] / tn};
  const float x_world[3] = {cosf(ev.yaw), sinf(ev.yaw), 0.0f};
  float y_body[3], x_body[3];
  cross3(z_body, x_world, y_body);
  const float yn = norm3(y_body);
  for (int k = 0; k < 3; k++)
    y_body[k] /= yn;
  cross3(y_body, z_body, x_body);
  const float jz = dot3(ev.jerk, z_body);
  float h[3];
  for (int k = 0; k < 3; k++)
    h[k] = (ev.jerk[k] - jz * z_body[k]) / tn;
  ev.omega[0] = -dot3(h, y_body);
  ev.omega[1] = dot3(h, x_body);
  ev.omega[2] = z_body[2] * dyaw;
  ev.valid = 1;
  return ev;
}

static void stretch(crtp_poly4d *p, float s) {
  const float recip = 1.0f / s;
  for (int d = 0; d < 4; d++) {
    float scale = recip;
    for (int i = 1; i < CRTP_PP_SIZE; i++) {
      p->p[d][i] *= scale;
      scale *= recip;
    }
  }
  p->duration_s *= s;
}

/* rotate about z by the yaw shift, then translate */
static void transform(crtp_traj_eval *ev, const float shift[3], float rotation) {
  const float r = crtp_normalize_radians(rotation), c = cosf(r), s = sinf(r);
  float *v[3] = {ev->pos, ev->vel, ev->acc};
  for (int k = 0; k < 3; k++) {
    const float x = v[k][0], y = v[k][1];
    v[k][0] = c * x - s * y;
    v[k][1] = s * x + c * y;
  }
  ev->yaw += r;
  for (int k = 0; k < 3; k++)
    ev->pos[k] += shift[k];
}

static float total_duration(const crtp_piecewise *t) {
  float total = 0.0f;
  for (int i = 0; i < t->n_pieces; i++) {
    crtp_poly4d piece;
    crtp_piece(t, i, &piece);
    total += piece.duration_s * t->timescale;
  }
  return total;
}

crtp_traj_eval crtp_piecewise_eval(const crtp_piecewise *t, float t_s, int reversed) {
  if (t->n_pieces < 1) {
    crtp_traj_eval invalid;
    memset(&invalid, 0, sizeof invalid);
    return invalid;
  }
  float rel = t_s - t->t_begin_s;
  if (reversed) rel = total_duration(t) - rel; /* the same path backwards */
  crtp_poly4d piece;
  for (int i = 0; i < t->n_pieces; i++) {
    crtp_piece(t, i, &piece);
    if (rel <= piece.duration_s * t->timescale) {
      if (rel < 0.0f) rel = 0.0f;
      stretch(&piece, t->timescale);
      crtp_traj_eval ev = crtp_poly4d_eval(&piece, rel);
      if (reversed)
        for (int k = 0; k < 3; k++) {
          ev.vel[k] = -ev.vel[k];
          ev.jerk[k] = -ev.jerk[k];
          ev.omega[k] = -ev.omega[k];
        }
      transform(&ev, t->shift, t->shift_yaw);
      return ev;
    }
    rel -= piece.duration_s * t->timescale;
  }
  /* past the end: the end point, at rest */
  crtp_piece(t, reversed ? 0 : t->n_pieces - 1, &piece);
  crtp_traj_eval ev = crtp_poly4d_eval(&piece, reversed ? 0.0f : piece.duration_s);
  transform(&ev, t->shift, t->shift_yaw);
  memset(ev.vel, 0, sizeof ev.vel);
  memset(ev.acc, 0, sizeof ev.acc);
  memset(ev.jerk, 0, sizeof ev.jerk);
  memset(ev.omega, 0, sizeof ev.omega);
  return ev;
}

void crtp_planner_init(crtp_planner *p) {
  memset(p, 0, sizeof *p);
  p->state = CRTP_PLAN_IDLE;
  p->traj.timescale = 1.0f;
}

static int finished(const crtp_planner *p, float t_s) {
  return t_s - p->traj.t_begin_s >= total_duration(&p->traj);
}

crtp_traj_eval crtp_planner_goal(crtp_planner *p, float t_s) {
  crtp_traj_eval invalid;
  memset(&invalid, 0, sizeof invalid);
  switch (p->state) {
  case CRTP_PLAN_LANDING:
    if (finished(p, t_s)) p->state = CRTP_PLAN_IDLE;
    /* the landing's last point is still the goal of this call */
    return crtp_piecewise_eval(&p->traj, t_s, p->reversed);
  case CRTP_PLAN_FLYING:
    return crtp_piecewise_eval(&p->traj, t_s, p->reversed);
  default:
    return invalid;
  }
}

/* One planned piece from (pos, yaw, vel, omega_z, acc) to a hover point at rest. */
static void plan_piece(crtp_planner *p, float duration_s, const float p0[3], float y0,
                       const float v0[3], float dy0, const float a0[3], const float p1[3], float y1,
                       const float v1[3], float dy1, float t_s) {
  crtp_piecewise *t = &p->traj;
  memset(t, 0, sizeof *t);
  t->n_pieces = 1;
  t->timescale = 1.0f;
  t->t_begin_s = t_s;
  t->planned.duration_s = duration_s;
  for (int k = 0; k < 3; k++)
    poly7_no_jerk(t->planned.p[k], duration_s, p0[k], v0[k], a0[k], p1[k], v1[k], 0.0f);
  poly7_no_jerk(t->planned.p[3], duration_s, y0, dy0, 0.0f, y1, dy1, 0.0f);
  p->reversed = 0;
}

static void takeoff_or_landing(crtp_planner *p, const float pos[3], float yaw, float height,
                               float hover_yaw, float duration_s, float t_s) {
  const float hover[3] = {pos[0], pos[1], height}, zero[3] = {0, 0, 0};
  const float curr = crtp_normalize_radians(yaw);
  const float goal = curr + shortest_signed_angle(curr, crtp_normalize_radians(hover_yaw));
  plan_piece(p, duration_s, pos, curr, zero, 0.0f, zero, hover, goal, zero, 0.0f, t_s);
}

int crtp_planner_takeoff(crtp_planner *p, const float pos[3], float yaw, float height,
                         float hover_yaw, float duration_s, float t_s) {
  if (p->state != CRTP_PLAN_IDLE) return 1;
  takeoff_or_landing(p, pos, yaw, height, hover_yaw, duration_s, t_s);
  p->state = CRTP_PLAN_FLYING;
  return 0;
}

int crtp_planner_land(crtp_planner *p, const float pos[3], float yaw, float height, float hover_yaw,
                      float duration_s, float t_s) {
  if (p->state == CRTP_PLAN_LANDING) return 1;
  takeoff_or_landing(p, pos, yaw, height, hover_yaw, duration_s, t_s);
  p->state = CRTP_PLAN_LANDING;
  return 0;
}

int crtp_planner_go_to_from(crtp_planner *p, const crtp_traj_eval *from, int relative, int linear,
                            const float hover_in[3], float hover_yaw, float duration_s, float t_s) {
  float hover[3] = {hover_in[0], hover_in[1], hover_in[2]};
  if (relative) {
    for (int k = 0; k < 3; k++)
      hover[k] += from->pos[k];
    hover_yaw += from->yaw;
  }
  const float curr = crtp_normalize_radians(from->yaw);
  const float delta = shortest_signed_angle(curr, crtp_normalize_radians(hover_yaw));
  const float goal = curr + delta, zero[3] = {0, 0, 0};
  if (linear) {
    float vel[3];
    for (int k = 0; k < 3; k++)
      vel[k] = (hover[k] - from->pos[k]) / duration_s;
    const float omz = delta / duration_s;
    plan_piece(p, duration_s, from->pos, curr, vel, omz, zero, hover, goal, vel, omz, t_s);
  } else {
    plan_piece(p, duration_s, from->pos, curr, from->vel, from->omega[2], from->acc, hover, goal,
               zero, 0.0f, t_s);
  }
  p->state = CRTP_PLAN_FLYING;
  return 0;
}

int crtp_planner_start_trajectory(crtp_planner *p, const uint8_t *memory, int n_pieces,
                                  float timescale, int reversed, int relative_position,
                                  int relative_yaw, const float start_pos[3], float start_yaw,
                                  float t_s) {
  crtp_piecewise *t = &p->traj;
  memset(t, 0, sizeof *t);
  t->memory = memory;
  t->from_memory = 1;
  t->n_pieces = n_pieces;
  t->timescale = timescale;
  t->t_begin_s = t_s;
  p->reversed = reversed;
  p->state = CRTP_PLAN_FLYING;
  if (relative_position) {
    const crtp_traj_eval init = crtp_piecewise_eval(t, t_s, reversed);
    for (int k = 0; k < 3; k++)
      t->shift[k] = start_pos[k] - init.pos[k];
    if (relative_yaw)
      t->shift_yaw = shortest_signed_angle(crtp_normalize_radians(init.yaw),
                                           crtp_normalize_radians(start_yaw));
  }
  return 0;
}
