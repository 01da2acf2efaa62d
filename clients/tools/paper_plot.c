#include "paper_plot.h"

#include "plot_canvas.h"

#include <cairo-svg.h>
#include <cairo.h>
#include <fontconfig/fontconfig.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* The paper's colours: green set point, grey white-box, magenta ODE. */
static const plot_rgb colour_setpoint = {0.10, 0.78, 0.10};
static const plot_rgb colour_wb = {0.42, 0.42, 0.42};
static const plot_rgb colour_ode = {0.85, 0.00, 0.85};

/* Design size; everything scales with the figure height. */
#define DESIGN_HEIGHT_PX 760.0

void paper_plot_style_default(paper_plot_style *style) {
  style->title = "white-box vs ODE";
  style->label_wb = "white-box model (Bullet)";
  style->label_ode = "black-box model (Kooi ODE)";
  style->panel_b = PAPER_PLOT_PANEL_PITCH;
  style->bar_every_rows = 24;
  style->bar_length_px = 26.0;
  style->width_px = 1600;
  style->height_px = 760;
}

/* ---- plot_axes: a pixel rectangle and the data range mapped onto it -----------------------------
 */

/* ---- text ------------------------------------------------------------------------------- */

/* ---- data ------------------------------------------------------------------------------- */

/* Numbers the places the vehicle is sent to, in order, as the paper's Fig. 3b does: 1 is the
 * start, then every set point the command jumps to (a move of more than 0.25 m between rows;
 * a set point moving smoothly along a path gets no numbers). Visits of the same place share
 * one label, "2,4". */
#define WAYPOINT_JUMP_M 0.25
#define WAYPOINT_MAX 24
static void draw_waypoint_labels(const plot_canvas *cv, const plot_axes *a,
                                 const paper_plot_series *s) {
  double wx[WAYPOINT_MAX], wz[WAYPOINT_MAX];
  char label[WAYPOINT_MAX][64];
  int n_places = 0, visit = 0, jumped = 0;

  for (size_t i = 0; i <= s->n_rows; i++) {
    double x, z;
    if (i == 0) { /* the start */
      x = s->wb_x_m[0];
      z = s->wb_z_m[0];
    } else {
      x = s->setpoint_x_m[i - 1];
      z = s->setpoint_z_m[i - 1];
      if (i > 1) {
        const double dx = x - s->setpoint_x_m[i - 2], dz = z - s->setpoint_z_m[i - 2];
        if (dx * dx + dz * dz <= WAYPOINT_JUMP_M * WAYPOINT_JUMP_M) continue;
        jumped = 1;
      }
    }
    visit++;
    int k = 0;
    while (k < n_places && (fabs(wx[k] - x) > 1e-6 || fabs(wz[k] - z) > 1e-6))
      k++;
    if (k == n_places) {
      if (n_places == WAYPOINT_MAX) break;
      wx[k] = x;
      wz[k] = z;
      label[k][0] = '\0';
      n_places++;
    }
    const size_t used = strlen(label[k]);
    snprintf(label[k] + used, sizeof label[k] - used, used ? ",%d" : "%d", visit);
  }
  if (!jumped) return;
  plot_set_colour(cv->cr, colour_setpoint);
  for (int k = 0; k < n_places; k++) {
    const double px = plot_px(a, wx[k]), py = plot_py(a, wz[k]);
    /* labels lean into the plot so that the edge never cuts them */
    const double halign = px > a->x0 + 0.5 * a->w ? 1.0 : 0.0;
    const double nudge = (halign > 0.5 ? -6.0 : 6.0) * cv->unit;
    plot_text(cv, px + nudge, py - 6.0 * cv->unit, 18.0, 1, halign, 1.0, label[k]);
  }
}

/* Panel (a): x-z paths and vehicle bars. */
static void draw_path_panel(const plot_canvas *cv, const paper_plot_series *s,
                            const paper_plot_style *st, double left, double top, double width,
                            double height) {
  cairo_t *cr = cv->cr;
  const double u = cv->unit;
  plot_axes a = plot_panel_axes(u, left, top, width, height);
  double xlo = s->wb_x_m[0], xhi = xlo, zlo = s->wb_z_m[0], zhi = zlo;
  plot_range(s->wb_x_m, s->n_rows, &xlo, &xhi);
  plot_range(s->ode_x_m, s->n_rows, &xlo, &xhi);
  plot_range(s->setpoint_x_m, s->n_rows, &xlo, &xhi);
  plot_range(s->wb_z_m, s->n_rows, &zlo, &zhi);
  plot_range(s->ode_z_m, s->n_rows, &zlo, &zhi);
  plot_range(s->setpoint_z_m, s->n_rows, &zlo, &zhi);
  /* room at the top for the legend */
  plot_fit(&a, xlo, xhi, zlo, zhi + 0.22 * (zhi - zlo + 1e-3), 10, 8);

  plot_text(cv, a.x0, top + 14.0 * u, 16.0, 1, 0.0, 0.5, "(a) path in the x-z plane");
  plot_draw_axes(cv, &a, "x [m]", "z [m]");

  plot_clip(cr, &a);
  plot_set_colour(cr, colour_setpoint);
  cairo_set_line_width(cr, 2.2 * u);
  plot_polyline(cr, &a, s->setpoint_x_m, s->setpoint_z_m, s->n_rows);
  cairo_set_line_width(cr, 1.0 * u);
  plot_set_colour(cr, colour_wb);
  plot_polyline(cr, &a, s->wb_x_m, s->wb_z_m, s->n_rows);
  plot_set_colour(cr, colour_ode);
  plot_polyline(cr, &a, s->ode_x_m, s->ode_z_m, s->n_rows);
  const size_t every = st->bar_every_rows > 0 ? st->bar_every_rows : 1;
  for (size_t i = 0; i < s->n_rows; i += every) {
    plot_vehicle(cv, plot_px(&a, s->wb_x_m[i]), plot_py(&a, s->wb_z_m[i]), s->wb_pitch_deg[i],
                 st->bar_length_px, colour_wb);
    plot_vehicle(cv, plot_px(&a, s->ode_x_m[i]), plot_py(&a, s->ode_z_m[i]), s->ode_pitch_deg[i],
                 st->bar_length_px, colour_ode);
  }
  draw_waypoint_labels(cv, &a, s);
  cairo_restore(cr);

  char every_text[64];
  snprintf(every_text, sizeof every_text, "vehicle every %zu rows", every);
  const plot_legend_entry legend[] = {
      {PLOT_LEGEND_LINE, colour_setpoint, "commanded set point"},
      {PLOT_LEGEND_VEHICLE, colour_wb, st->label_wb ? st->label_wb : ""},
      {PLOT_LEGEND_VEHICLE, colour_ode, st->label_ode ? st->label_ode : ""},
  };
  plot_legend(cv, &a, legend, 3);
  plot_set_colour(cr, plot_ink_colour);
  plot_text(cv, a.x0 + a.w, top + 14.0 * u, 12.0, 0, 1.0, 0.5, every_text);
}

/* Panel (b): pitch against time. */
static void draw_pitch_panel(const plot_canvas *cv, const paper_plot_series *s,
                             const paper_plot_style *st, double left, double top, double width,
                             double height) {
  cairo_t *cr = cv->cr;
  const double u = cv->unit;
  plot_axes a = plot_panel_axes(u, left, top, width, height);
  double tlo = s->time_s[0], thi = tlo, plo = s->wb_pitch_deg[0], phi = plo;
  plot_range(s->time_s, s->n_rows, &tlo, &thi);
  plot_range(s->wb_pitch_deg, s->n_rows, &plo, &phi);
  plot_range(s->ode_pitch_deg, s->n_rows, &plo, &phi);
  plot_fit(&a, tlo, thi, plo, phi + 0.22 * (phi - plo + 1e-3), 10, 8);

  plot_text(cv, a.x0, top + 14.0 * u, 16.0, 1, 0.0, 0.5, "(b) pitch");
  plot_draw_axes(cv, &a, "time [s]", "pitch [deg]  (positive = nose up)");

  plot_clip(cr, &a);
  if (a.ymin < 0.0 && a.ymax > 0.0) {
    plot_set_colour(cr, plot_ink_colour);
    cairo_set_line_width(cr, 0.8 * u);
    cairo_move_to(cr, a.x0, plot_py(&a, 0.0));
    cairo_line_to(cr, a.x0 + a.w, plot_py(&a, 0.0));
    cairo_stroke(cr);
  }
  cairo_set_line_width(cr, 1.8 * u);
  plot_set_colour(cr, colour_wb);
  plot_polyline(cr, &a, s->time_s, s->wb_pitch_deg, s->n_rows);
  plot_set_colour(cr, colour_ode);
  plot_polyline(cr, &a, s->time_s, s->ode_pitch_deg, s->n_rows);
  cairo_restore(cr);

  const plot_legend_entry legend[] = {
      {PLOT_LEGEND_LINE, colour_wb, st->label_wb ? st->label_wb : ""},
      {PLOT_LEGEND_LINE, colour_ode, st->label_ode ? st->label_ode : ""},
  };
  plot_legend(cv, &a, legend, 2);
}

static double xz_distance(const double *x, const double *z, const paper_plot_series *s, size_t i) {
  return hypot(x[i] - s->setpoint_x_m[i], z[i] - s->setpoint_z_m[i]);
}

/* Panel (b), alternative: each run's x-z distance to the commanded position against time. */
static void draw_error_panel(const plot_canvas *cv, const paper_plot_series *s,
                             const paper_plot_style *st, double left, double top, double width,
                             double height) {
  cairo_t *cr = cv->cr;
  const double u = cv->unit;
  plot_axes a = plot_panel_axes(u, left, top, width, height);
  double tlo = s->time_s[0], thi = tlo, elo = 0.0, ehi = 0.0;
  plot_range(s->time_s, s->n_rows, &tlo, &thi);
  for (size_t i = 0; i < s->n_rows; i++) {
    const double e[2] = {xz_distance(s->wb_x_m, s->wb_z_m, s, i),
                         xz_distance(s->ode_x_m, s->ode_z_m, s, i)};
    plot_range(e, 2, &elo, &ehi);
  }
  plot_fit(&a, tlo, thi, elo, ehi + 0.22 * (ehi - elo + 1e-3), 10, 8);

  plot_text(cv, a.x0, top + 14.0 * u, 16.0, 1, 0.0, 0.5, "(b) distance to the set point");
  plot_draw_axes(cv, &a, "time [s]", "|(x, z) - set point| [m]");

  plot_clip(cr, &a);
  cairo_set_line_width(cr, 1.8 * u);
  const double *xs[2] = {s->wb_x_m, s->ode_x_m}, *zs[2] = {s->wb_z_m, s->ode_z_m};
  const plot_rgb colours[2] = {colour_wb, colour_ode};
  for (int k = 0; k < 2; k++) {
    plot_set_colour(cr, colours[k]);
    cairo_move_to(cr, plot_px(&a, s->time_s[0]), plot_py(&a, xz_distance(xs[k], zs[k], s, 0)));
    for (size_t i = 1; i < s->n_rows; i++)
      cairo_line_to(cr, plot_px(&a, s->time_s[i]), plot_py(&a, xz_distance(xs[k], zs[k], s, i)));
    cairo_stroke(cr);
  }
  cairo_restore(cr);

  const plot_legend_entry legend[] = {
      {PLOT_LEGEND_LINE, colour_wb, st->label_wb ? st->label_wb : ""},
      {PLOT_LEGEND_LINE, colour_ode, st->label_ode ? st->label_ode : ""},
  };
  plot_legend(cv, &a, legend, 2);
}

static void draw_figure(cairo_t *cr, const paper_plot_series *s, const paper_plot_style *st) {
  const double w = st->width_px, h = st->height_px;
  const plot_canvas cv = {cr, h / DESIGN_HEIGHT_PX};
  cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
  cairo_paint(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  plot_set_colour(cr, plot_ink_colour);
  plot_text(&cv, w / 2.0, 26.0 * cv.unit, 20.0, 1, 0.5, 0.5, st->title ? st->title : "");
  const double top = 50.0 * cv.unit;
  draw_path_panel(&cv, s, st, 0.0, top, w / 2.0, h - top);
  if (st->panel_b == PAPER_PLOT_PANEL_ERROR)
    draw_error_panel(&cv, s, st, w / 2.0, top, w / 2.0, h - top);
  else
    draw_pitch_panel(&cv, s, st, w / 2.0, top, w / 2.0, h - top);
}

/* ---- output ----------------------------------------------------------------------------- */

static int series_valid(const paper_plot_series *s, char *err, size_t err_size) {
  const double *cols[] = {s->time_s,        s->wb_x_m,       s->wb_z_m,
                          s->wb_pitch_deg,  s->ode_x_m,      s->ode_z_m,
                          s->ode_pitch_deg, s->setpoint_x_m, s->setpoint_z_m};
  if (s->n_rows < 2) {
    plot_set_err(err, err_size, "plot needs at least 2 rows, got %zu", s->n_rows);
    return 0;
  }
  for (size_t c = 0; c < sizeof cols / sizeof cols[0]; c++) {
    if (cols[c] == NULL) {
      plot_set_err(err, err_size, "plot series column %zu is NULL", c);
      return 0;
    }
    for (size_t i = 0; i < s->n_rows; i++) {
      if (!isfinite(cols[c][i])) {
        plot_set_err(err, err_size, "plot series column %zu row %zu is not finite", c, i);
        return 0;
      }
    }
  }
  return 1;
}

typedef struct {
  const paper_plot_series *series;
  const paper_plot_style *style;
} paper_plot_job;

static void draw_job(cairo_t *cr, const void *ctx) {
  const paper_plot_job *job = ctx;
  draw_figure(cr, job->series, job->style);
}

int paper_plot_write(const paper_plot_series *series, const paper_plot_style *style,
                     const char *path_base, char *err, size_t err_size) {
  if (series == NULL || style == NULL || path_base == NULL) {
    plot_set_err(err, err_size, "paper_plot_write: NULL argument");
    return -1;
  }
  if (style->width_px < 200 || style->height_px < 100) {
    plot_set_err(err, err_size, "plot size %dx%d is too small", style->width_px, style->height_px);
    return -1;
  }
  if (!series_valid(series, err, err_size)) return -1;

  paper_plot_job job = {series, style};
  return plot_write(style->width_px, style->height_px, draw_job, &job, path_base, err, err_size);
}

void paper_plot_release_static_data(void) {
  cairo_debug_reset_static_data();
  FcFini();
}
