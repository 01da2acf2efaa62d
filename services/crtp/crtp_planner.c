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
  if (p->compressed) return t_s - p->comp.t_begin_s >= p->comp.duration_s;
  return t_s - p->traj.t_begin_s >= total_duration(&p->traj);
}

static crtp_traj_eval plan_eval(crtp_planner *p, float t_s) {
  if (p->compressed) return crtp_compressed_eval(&p->comp, t_s);
  return crtp_piecewise_eval(&p->traj, t_s, p->reversed);
}

crtp_traj_eval crtp_planner_goal(crtp_planner *p, float t_s) {
  crtp_traj_eval invalid;
  memset(&invalid, 0, sizeof invalid);
  switch (p->state) {
  case CRTP_PLAN_LANDING:
    if (finished(p, t_s)) p->state = CRTP_PLAN_IDLE;
    /* the landing's last point is still the goal of this call */
    return plan_eval(p, t_s);
  case CRTP_PLAN_FLYING:
    return plan_eval(p, t_s);
  default:
    return invalid;
  }
}

/* One planned piece from (pos, yaw, vel, omega_z, acc) to (pos, yaw, vel, omega_z, acc), zero
 * jerk at both ends (piecewise_plan_7th_order_no_jerk); the yaw's acceleration is 0 at both. */
static void plan_piece(crtp_planner *p, float duration_s, const float p0[3], float y0,
                       const float v0[3], float dy0, const float a0[3], const float p1[3], float y1,
                       const float v1[3], float dy1, const float a1[3], float t_s) {
  crtp_piecewise *t = &p->traj;
  memset(t, 0, sizeof *t);
  t->n_pieces = 1;
  t->timescale = 1.0f;
  t->t_begin_s = t_s;
  t->planned.duration_s = duration_s;
  for (int k = 0; k < 3; k++)
    poly7_no_jerk(t->planned.p[k], duration_s, p0[k], v0[k], a0[k], p1[k], v1[k], a1[k]);
  poly7_no_jerk(t->planned.p[3], duration_s, y0, dy0, 0.0f, y1, dy1, 0.0f);
  p->reversed = 0;
  p->compressed = 0;
}

static void takeoff_or_landing(crtp_planner *p, const float pos[3], float yaw, float height,
                               float hover_yaw, float duration_s, float t_s) {
  const float hover[3] = {pos[0], pos[1], height}, zero[3] = {0, 0, 0};
  const float curr = crtp_normalize_radians(yaw);
  const float goal = curr + shortest_signed_angle(curr, crtp_normalize_radians(hover_yaw));
  plan_piece(p, duration_s, pos, curr, zero, 0.0f, zero, hover, goal, zero, 0.0f, zero, t_s);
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
    plan_piece(p, duration_s, from->pos, curr, vel, omz, zero, hover, goal, vel, omz, zero, t_s);
  } else {
    plan_piece(p, duration_s, from->pos, curr, from->vel, from->omega[2], from->acc, hover, goal,
               zero, 0.0f, zero, t_s);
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
  p->compressed = 0;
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

int crtp_planner_spiral_from(crtp_planner *p, const crtp_traj_eval *from, int sideways,
                             int clockwise, float angle_rad, float radius0_m, float radius1_m,
                             float ascent_m, float duration_s, float t_s) {
  /* the firmware's limits: at most one turn either way, no negative radius */
  if (angle_rad > 2.0f * PI_F) angle_rad = 2.0f * PI_F;
  if (angle_rad < -2.0f * PI_F) angle_rad = -2.0f * PI_F;
  if (radius0_m < 0.0f) radius0_m = 0.0f;
  if (radius1_m < 0.0f) radius1_m = 0.0f;
  /* sense +1 clockwise, -1 counter-clockwise; the heading turns by -sense x angle */
  const float sense = clockwise ? 1.0f : -1.0f;
  const float omz = -sense * angle_rad / duration_s;
  const float dz = ascent_m / duration_s, dr = (radius1_m - radius0_m) / duration_s;
  const float yaw0 = crtp_normalize_radians(from->yaw), yaw1 = yaw0 - sense * angle_rad;
  const float c0 = cosf(yaw0), s0 = sinf(yaw0), c1 = cosf(yaw1), s1 = sinf(yaw1);
  const float r0 = radius0_m, r1 = radius1_m, w2 = omz * omz;
  float centre[2], end[2], v0[3], v1[3], a0[3], a1[3];
  if (sideways) { /* the centre ahead of the nose: the vehicle circles it sideways */
    centre[0] = from->pos[0] + sense * r0 * c0;
    centre[1] = from->pos[1] + sense * r0 * s0;
    end[0] = -sense * r1 * c1;
    end[1] = -sense * r1 * s1;
    v0[0] = sense * (r0 * s0 * omz - dr * c0);
    v0[1] = sense * (-r0 * c0 * omz - dr * s0);
    v1[0] = sense * (r1 * s1 * omz - dr * c1);
    v1[1] = sense * (-r1 * c1 * omz - dr * s1);
    a0[0] = sense * (r0 * c0 * w2 + 2.0f * dr * s0 * omz);
    a0[1] = sense * (r0 * s0 * w2 - 2.0f * dr * c0 * omz);
    a1[0] = sense * (r1 * c1 * w2 + 2.0f * dr * s1 * omz);
    a1[1] = sense * (r1 * s1 * w2 - 2.0f * dr * c1 * omz);
  } else { /* the centre beside the vehicle: it flies forward along the circle */
    centre[0] = from->pos[0] + sense * r0 * s0;
    centre[1] = from->pos[1] - sense * r0 * c0;
    end[0] = -sense * r1 * s1;
    end[1] = sense * r1 * c1;
    v0[0] = -sense * (r0 * c0 * omz + dr * s0);
    v0[1] = sense * (-r0 * s0 * omz + dr * c0);
    v1[0] = -sense * (r1 * c1 * omz + dr * s1);
    v1[1] = sense * (-r1 * s1 * omz + dr * c1);
    a0[0] = sense * (r0 * s0 * w2 - 2.0f * dr * c0 * omz);
    a0[1] = sense * (-r0 * c0 * w2 - 2.0f * dr * s0 * omz);
    a1[0] = sense * (r1 * s1 * w2 - 2.0f * dr * c1 * omz);
    a1[1] = sense * (-r1 * c1 * w2 - 2.0f * dr * s1 * omz);
  }
  v0[2] = v1[2] = dz;
  a0[2] = a1[2] = 0.0f;
  const float p1[3] = {centre[0] + end[0], centre[1] + end[1], from->pos[2] + ascent_m};
  plan_piece(p, duration_s, from->pos, yaw0, v0, omz, a0, p1, yaw1, v1, omz, a1, t_s);
  p->state = CRTP_PLAN_FLYING;
  return 0;
}

/* ---- compressed trajectories (pptraj_compressed behaviour) ----------------------------------
 * Layout: the start x, y, z (mm) and yaw (0.1 deg) as i16, then pieces: a header byte (2 bits of
 * storage type for x, y, z, yaw from the low bits: 0 constant, 1 linear, 2 Bezier of degree 3,
 * 3 of degree 7), the duration in ms (u16; 0 ends the trajectory) and, per coordinate, the
 * control points after the first (0, 1, 3 or 7 i16; the first is the previous piece's end). */

#define COMP_DISTANCE_SCALE 1000.0                  /* stored in mm */
#define COMP_ANGLE_SCALE (1800.0f / PI_F)           /* stored in 0.1 deg */
static const uint8_t comp_points[4] = {0, 1, 3, 7}; /* stored control points per type */
static const int factorial[CRTP_PP_SIZE] = {1, 1, 2, 6, 24, 120, 720, 5040};

static int16_t comp_i16(const uint8_t *b) {
  return (int16_t)crtp_get_u16(b);
}

typedef struct {
  uint8_t type[4];
  uint16_t duration_ms;
  size_t body, next; /* offsets in the memory */
} comp_header;

/* The header of the piece at off. 0 when there is no further piece: a duration of 0, or a piece
 * that does not fit the memory (the firmware would read past it: taken as the end). */
static int comp_header_at(const crtp_compressed *c, size_t off, comp_header *h) {
  if (off == CRTP_COMP_NONE || off + 3 > c->memory_len) return 0;
  const uint8_t byte = c->memory[off];
  size_t points = 0;
  for (int k = 0; k < 4; k++) {
    h->type[k] = (uint8_t)((byte >> (2 * k)) & 3u);
    points += comp_points[h->type[k]];
  }
  h->duration_ms = crtp_get_u16(c->memory + off + 1);
  h->body = off + 3;
  h->next = h->body + 2 * points;
  return h->duration_ms > 0 && h->next <= c->memory_len;
}

/* Control points (Bernstein form on [0, 1]) to power-form coefficients, then stretched over the
 * piece's duration (polybezier, polylinear). */
static void bezier_to_poly(float c[CRTP_PP_SIZE], float duration_s, const float *x, int n_points) {
  memset(c, 0, CRTP_PP_SIZE * sizeof c[0]);
  if (n_points == 1) {
    c[0] = x[0];
    return;
  }
  if (n_points == 2) {
    c[0] = x[0];
    c[1] = (x[1] - x[0]) / duration_s;
    return;
  }
  const int degree = n_points - 1;
  for (int j = 0; j <= degree; j++) {
    float sum = 0.0f;
    int sign = (j % 2) ? -1 : 1;
    for (int i = 0; i <= j; i++, sign = -sign)
      sum += (float)sign * x[i] / (float)factorial[i] / (float)factorial[j - i];
    c[j] = sum * (float)factorial[degree] / (float)factorial[degree - j];
  }
  const float recip = 1.0f / duration_s;
  float scale = recip;
  for (int i = 1; i < CRTP_PP_SIZE; i++) {
    c[i] *= scale;
    scale *= recip;
  }
}

/* The current piece's polynomials from its bytes and the previous piece's end. */
static void comp_load_piece(crtp_compressed *c, const crtp_traj_eval *prev_end) {
  comp_header h;
  memset(&c->poly, 0, sizeof c->poly);
  if (!comp_header_at(c, c->piece, &h)) {
    /* the terminating piece (duration 0: it is passed at once) or past the end: the previous
     * end, held. The firmware decodes a terminator's points with its header's types, which
     * gives a NaN hold point unless they are all constant; here the types are constant. */
    memset(h.type, 0, sizeof h.type);
    h.duration_ms = 0;
    h.body = 0;
  }
  c->poly.duration_s = (float)(h.duration_ms / 1000.0);
  const float first[4] = {prev_end->pos[0], prev_end->pos[1], prev_end->pos[2], prev_end->yaw};
  size_t at = h.body;
  for (int k = 0; k < 4; k++) {
    float x[CRTP_PP_SIZE];
    const int n = comp_points[h.type[k]] + 1;
    const float scale = k < 3 ? (float)COMP_DISTANCE_SCALE : COMP_ANGLE_SCALE;
    x[0] = first[k];
    for (int i = 1; i < n; i++, at += 2)
      x[i] = (float)comp_i16(c->memory + at) / scale;
    bezier_to_poly(c->poly.p[k], c->poly.duration_s, x, n);
  }
}

static void comp_rewind(crtp_compressed *c) {
  crtp_traj_eval start;
  memset(&start, 0, sizeof start);
  const uint8_t *b = c->memory + c->start;
  for (int k = 0; k < 3; k++)
    start.pos[k] = (float)(comp_i16(b + 2 * k) / COMP_DISTANCE_SCALE);
  start.yaw = (float)comp_i16(b + 6) / COMP_ANGLE_SCALE;
  c->piece = c->start + 8;
  c->piece_t_begin_rel_s = 0.0f;
  comp_load_piece(c, &start);
}

static void comp_advance(crtp_compressed *c) {
  const crtp_traj_eval end = crtp_poly4d_eval(&c->poly, c->poly.duration_s);
  comp_header h;
  c->piece_t_begin_rel_s += c->poly.duration_s;
  c->piece = comp_header_at(c, c->piece, &h) ? h.next : CRTP_COMP_NONE;
  comp_load_piece(c, &end);
}

int crtp_compressed_load(crtp_compressed *c, const uint8_t *memory, size_t memory_len,
                         size_t offset) {
  memset(c, 0, sizeof *c);
  if (offset + 8 > memory_len) return -1;
  c->memory = memory;
  c->memory_len = memory_len;
  c->start = offset;
  uint32_t total_ms = 0;
  comp_header h;
  for (size_t off = offset + 8; comp_header_at(c, off, &h); off = h.next)
    total_ms += h.duration_ms;
  c->duration_s = (float)(total_ms / 1000.0);
  comp_rewind(c);
  return 0;
}

crtp_traj_eval crtp_compressed_eval(crtp_compressed *c, float t_s) {
  if (t_s < c->t_begin_s + c->piece_t_begin_rel_s) comp_rewind(c);
  while (c->piece != CRTP_COMP_NONE &&
         t_s >= c->t_begin_s + c->piece_t_begin_rel_s + c->poly.duration_s)
    comp_advance(c);
  crtp_traj_eval ev = crtp_poly4d_eval(&c->poly, t_s - (c->t_begin_s + c->piece_t_begin_rel_s));
  for (int k = 0; k < 3; k++)
    ev.pos[k] += c->shift[k];
  return ev;
}

int crtp_planner_start_compressed(crtp_planner *p, const uint8_t *memory, size_t memory_len,
                                  size_t offset, int relative, const float start_pos[3],
                                  float t_s) {
  crtp_compressed *c = &p->comp;
  if (crtp_compressed_load(c, memory, memory_len, offset) != 0) return -1;
  c->t_begin_s = t_s;
  p->reversed = 0;
  p->compressed = 1;
  p->state = CRTP_PLAN_FLYING;
  if (relative) {
    const crtp_traj_eval init = crtp_compressed_eval(c, c->t_begin_s);
    for (int k = 0; k < 3; k++)
      c->shift[k] = start_pos[k] - init.pos[k];
  }
  return 0;
}
