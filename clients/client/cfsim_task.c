/* Helpers of the environments' tasks (cfsim_vec.h): reference paths from the models' own shape
 * functions, a picture of a flight drawn with cairo, and the position action level (the
 * firmware's position controller, as the cf2firmware profile's client flies it). */
#include <cairo.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfs_units.h"
#include "cfsim_vec.h"
#include "fw_params.h"
#include "fw_position.h"
#include "fw_trajectory.h"
#include "trajectory.h"

#define PAPER_CLIENT_RATE_HZ 48.0 /* the paper's shapes advance one set point per 48 Hz call */

int cfsim_reference(const char *shape, double t_s, double pos_m[3]) {
  static const char *const paper[] = {"lemniscate", "line", "triangle", "rectangle"};
  static const int paper_shape[] = {TRAJECTORY_LEMNISCATE, TRAJECTORY_LINE, TRAJECTORY_TRIANGLE,
                                    TRAJECTORY_RECTANGLE};
  if (!shape || !pos_m || !(t_s >= 0)) return CFSIM_CLIENT_EINVAL;
  for (int i = 0; i < 4; i++)
    if (strcmp(shape, paper[i]) == 0) {
      trajectory_setpoint(paper_shape[i], (long)floor(t_s * PAPER_CLIENT_RATE_HZ + 1e-9), pos_m);
      return 0;
    }
  for (int i = 0; fw_trajectory_shape_names[i]; i++)
    if (strcmp(shape, fw_trajectory_shape_names[i]) == 0) {
      fw_trajectory_params p;
      fw_trajectory_params_default(&p);
      p.shape = i;
      fw_trajectory_point pt;
      fw_trajectory_at(&p, t_s, &pt);
      memcpy(pos_m, pt.setpoint.position_m, 3 * sizeof(double));
      return 0;
    }
  return CFSIM_CLIENT_EINVAL;
}

int cfsim_render(const double *path_xyz, int n, const double *ref_xyz, int n_ref,
                 const double target_m[3], const double rpy_deg[3], int width, int height,
                 unsigned char *rgb) {
  if (width < 16 || height < 16 || width > 4096 || height > 4096 || !rgb || n < 0 || n_ref < 0 ||
      (n && !path_xyz) || (n_ref && !ref_xyz))
    return CFSIM_CLIENT_EINVAL;
  cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(s);
    return CFSIM_CLIENT_ERUN;
  }
  cairo_t *cr = cairo_create(s);
  /* the x-z plane (side view): a 3 m x 3 m window around what is drawn */
  double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
  const double *sets[3] = {path_xyz, ref_xyz, target_m};
  const int counts[3] = {n, n_ref, target_m ? 1 : 0};
  for (int k = 0; k < 3; k++)
    for (int i = 0; i < counts[k]; i++) {
      const double p[2] = {sets[k][3 * i], sets[k][3 * i + 2]};
      for (int a = 0; a < 2; a++) {
        if (p[a] < lo[a]) lo[a] = p[a];
        if (p[a] > hi[a]) hi[a] = p[a];
      }
    }
  if (lo[0] > hi[0]) lo[0] = lo[1] = -1, hi[0] = hi[1] = 1;
  double span = fmax(fmax(hi[0] - lo[0], hi[1] - lo[1]) * 1.2, 0.5);
  double cx = (lo[0] + hi[0]) / 2, cz = (lo[1] + hi[1]) / 2, scale = fmin(width, height) / span;
#define PX(x) (width / 2.0 + ((x)-cx) * scale)
#define PZ(z) (height / 2.0 - ((z)-cz) * scale)
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_source_rgb(cr, 0.85, 0.85, 0.85); /* the ground */
  cairo_rectangle(cr, 0, PZ(0), width, height);
  cairo_fill(cr);
  cairo_set_line_width(cr, 1.5);
  for (int k = 1; k >= 0; k--) { /* reference (grey dashes), then the path (blue) */
    const double *p = sets[k];
    if (counts[k] < 2) continue;
    if (k == 1) {
      const double dash = 4;
      cairo_set_dash(cr, &dash, 1, 0);
      cairo_set_source_rgb(cr, 0.5, 0.5, 0.5);
    } else {
      cairo_set_dash(cr, NULL, 0, 0);
      cairo_set_source_rgb(cr, 0.1, 0.3, 0.9);
    }
    cairo_move_to(cr, PX(p[0]), PZ(p[2]));
    for (int i = 1; i < counts[k]; i++)
      cairo_line_to(cr, PX(p[3 * i]), PZ(p[3 * i + 2]));
    cairo_stroke(cr);
  }
  if (target_m) { /* the target: a red cross */
    cairo_set_source_rgb(cr, 0.9, 0.1, 0.1);
    cairo_move_to(cr, PX(target_m[0]) - 6, PZ(target_m[2]));
    cairo_line_to(cr, PX(target_m[0]) + 6, PZ(target_m[2]));
    cairo_move_to(cr, PX(target_m[0]), PZ(target_m[2]) - 6);
    cairo_line_to(cr, PX(target_m[0]), PZ(target_m[2]) + 6);
    cairo_stroke(cr);
  }
  if (n > 0) { /* the vehicle: a bar at its pitch (nose-up positive), 0.1 m across */
    const double *p = &path_xyz[3 * (n - 1)];
    double pitch = rpy_deg ? rpy_deg[1] * CFS_DEG_TO_RAD : 0, half = 0.05 * scale + 4;
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 3);
    cairo_move_to(cr, PX(p[0]) - half * cos(pitch), PZ(p[2]) - half * sin(pitch));
    cairo_line_to(cr, PX(p[0]) + half * cos(pitch), PZ(p[2]) + half * sin(pitch));
    cairo_stroke(cr);
  }
#undef PX
#undef PZ
  cairo_destroy(cr);
  cairo_surface_flush(s);
  const unsigned char *data = cairo_image_surface_get_data(s);
  int stride = cairo_image_surface_get_stride(s);
  for (int y = 0; y < height; y++)
    for (int x = 0; x < width; x++) {
      uint32_t px;
      memcpy(&px, data + (size_t)y * stride + 4 * x, 4); /* native-endian xRGB */
      unsigned char *o = rgb + 3 * ((size_t)y * width + x);
      o[0] = (unsigned char)(px >> 16), o[1] = (unsigned char)(px >> 8), o[2] = (unsigned char)px;
    }
  cairo_surface_destroy(s);
  return 0;
}

/* ---- the position action level: the firmware's position and velocity PIDs ------------------ */

struct cfsim_position {
  int n;
  fw_position_params params;
  fw_position_state *state; /* per environment */
};

cfsim_position *cfsim_position_open(int n, double rate_hz, char *err, size_t errlen) {
  if (n < 1 || !(rate_hz >= 1 && rate_hz <= 10000)) {
    snprintf(err, errlen, "position controller: n = %d, rate %g Hz (1..10000)", n, rate_hz);
    return NULL;
  }
  cfsim_position *c = calloc(1, sizeof *c);
  if (c) c->state = calloc((size_t)n, sizeof *c->state);
  if (!c || !c->state) {
    free(c);
    snprintf(err, errlen, "out of memory");
    return NULL;
  }
  c->n = n;
  fw_position_params_default(&c->params);
  c->params.rate_hz = rate_hz; /* the PIDs' dt is the control period */
  for (int i = 0; i < n; i++)
    fw_position_init(&c->params, &c->state[i]);
  return c;
}

void cfsim_position_close(cfsim_position *c) {
  if (!c) return;
  free(c->state);
  free(c);
}

int cfsim_position_reset(cfsim_position *c, int i, const cfsim_observation *obs) {
  if (!c || !obs || i < 0 || i >= c->n) return CFSIM_CLIENT_EINVAL;
  fw_position_reset(&c->params, &c->state[i], obs->pos_m);
  return 0;
}

int cfsim_position_act(cfsim_position *c, const double *setpoints, const cfsim_observation *obs,
                       const unsigned char *skip, cfsim_action *out) {
  if (!c || !setpoints || !obs || !out) return CFSIM_CLIENT_EINVAL;
  for (int i = 0; i < c->n; i++) {
    if (skip && skip[i]) continue;
    const double *sp4 = &setpoints[4 * i];
    fw_setpoint target;
    memset(&target, 0, sizeof target);
    memcpy(target.position_m, sp4, 3 * sizeof(double));
    target.attitude_deg[2] = sp4[3];
    target.mode = (fw_setpoint_modes){.x = FW_MODE_ABS,
                                      .y = FW_MODE_ABS,
                                      .z = FW_MODE_ABS,
                                      .roll = FW_MODE_DISABLE,
                                      .pitch = FW_MODE_DISABLE,
                                      .yaw = FW_MODE_ABS,
                                      .quat = FW_MODE_DISABLE};
    /* the truth the observation carries (State: roll, legacy pitch nose up +, yaw) */
    fw_state estimate = fw_state_of(obs[i].rpy_deg, obs[i].quat_xyzw, obs[i].pos_m, obs[i].vel_ms);
    fw_position_output command;
    fw_position_update(&c->params, &c->state[i], &target, &estimate, &command);
    out[i] = (cfsim_action){.rpy_deg = {command.roll_deg, command.pitch_deg, sp4[3]},
                            .thrust_pwm = command.thrust,
                            .target_pos_m = {sp4[0], sp4[1], sp4[2]}};
  }
  return 0;
}
