#include "paper_plot.h"

#include <cairo-svg.h>
#include <cairo.h>
#include <fontconfig/fontconfig.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* The paper's colours: green set point, grey white-box, magenta ODE. */
typedef struct {
  double r, g, b;
} rgb;
static const rgb colour_setpoint = {0.10, 0.78, 0.10};
static const rgb colour_wb = {0.42, 0.42, 0.42};
static const rgb colour_ode = {0.85, 0.00, 0.85};
static const rgb colour_grid = {0.90, 0.90, 0.90};
static const rgb colour_ink = {0.0, 0.0, 0.0};

/* Design size; everything scales with the figure height. */
#define DESIGN_HEIGHT_PX 760.0
#define PLOT_PI 3.14159265358979323846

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

static void set_err(char *err, size_t err_size, const char *fmt, ...) {
  if (err == NULL || err_size == 0) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err, err_size, fmt, ap);
  va_end(ap);
}

/* ---- axes: a pixel rectangle and the data range mapped onto it ----------------------------- */

typedef struct {
  double x0, y0, w, h; /* plot area in device units, y0 at the top */
  double xmin, xmax, ymin, ymax;
  double xstep, ystep; /* tick spacing in data units */
} axes;

static double axes_px(const axes *a, double x) {
  return a->x0 + (x - a->xmin) / (a->xmax - a->xmin) * a->w;
}
static double axes_py(const axes *a, double y) {
  return a->y0 + a->h - (y - a->ymin) / (a->ymax - a->ymin) * a->h;
}

/* 1, 2 or 5 times a power of ten, giving about target_ticks intervals over range. */
static double nice_step(double range, int target_ticks) {
  const double raw = range / target_ticks;
  const double magnitude = pow(10.0, floor(log10(raw)));
  const double norm = raw / magnitude;
  const double mult = norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0;
  return mult * magnitude;
}

static void range_of(const double *v, size_t n, double *lo, double *hi) {
  for (size_t i = 0; i < n; i++) {
    if (v[i] < *lo) *lo = v[i];
    if (v[i] > *hi) *hi = v[i];
  }
}

/* Pads the data range by 5 % (and widens a flat range) and picks the tick steps. */
static void axes_fit(axes *a, double xlo, double xhi, double ylo, double yhi, int xticks,
                     int yticks) {
  if (xhi - xlo < 1e-9) xlo -= 0.5, xhi += 0.5;
  if (yhi - ylo < 1e-9) ylo -= 0.5, yhi += 0.5;
  const double xpad = 0.05 * (xhi - xlo), ypad = 0.05 * (yhi - ylo);
  a->xmin = xlo - xpad;
  a->xmax = xhi + xpad;
  a->ymin = ylo - ypad;
  a->ymax = yhi + ypad;
  a->xstep = nice_step(a->xmax - a->xmin, xticks);
  a->ystep = nice_step(a->ymax - a->ymin, yticks);
}

/* ---- text ------------------------------------------------------------------------------- */

typedef struct {
  cairo_t *cr;
  double unit; /* device units per design pixel */
} canvas;

static void set_colour(cairo_t *cr, rgb c) {
  cairo_set_source_rgb(cr, c.r, c.g, c.b);
}

/* Text anchored at (x, y): halign 0 left .. 1 right, valign 0 top .. 1 bottom. */
static void draw_text(const canvas *cv, double x, double y, double size, int bold, double halign,
                      double valign, const char *text) {
  cairo_t *cr = cv->cr;
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size * cv->unit);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, text, &ext);
  cairo_move_to(cr, x - ext.x_advance * halign, y - ext.y_bearing - ext.height * valign);
  cairo_show_text(cr, text);
}

static void draw_text_vertical(const canvas *cv, double x, double y, double size,
                               const char *text) {
  cairo_save(cv->cr);
  cairo_translate(cv->cr, x, y);
  cairo_rotate(cv->cr, -PLOT_PI / 2.0);
  draw_text(cv, 0.0, 0.0, size, 0, 0.5, 0.5, text);
  cairo_restore(cv->cr);
}

static void format_tick(double value, double step, char *buf, size_t size) {
  int decimals = (int)ceil(-log10(step) - 1e-9);
  if (decimals < 0) decimals = 0;
  if (fabs(value) < 1e-6 * step) value = 0.0; /* no "-0.0" */
  snprintf(buf, size, "%.*f", decimals, value);
}

/* Frame, grid, ticks with numbers, axis labels. */
static void draw_axes(const canvas *cv, const axes *a, const char *xlabel, const char *ylabel) {
  cairo_t *cr = cv->cr;
  const double u = cv->unit;
  char label[32];

  cairo_set_line_width(cr, 1.0 * u);
  const double x_first = ceil(a->xmin / a->xstep - 1e-9) * a->xstep;
  for (double x = x_first; x <= a->xmax + 1e-9 * a->xstep; x += a->xstep) {
    const double px = axes_px(a, x);
    set_colour(cr, colour_grid);
    cairo_move_to(cr, px, a->y0);
    cairo_line_to(cr, px, a->y0 + a->h);
    cairo_stroke(cr);
    set_colour(cr, colour_ink);
    cairo_move_to(cr, px, a->y0 + a->h);
    cairo_line_to(cr, px, a->y0 + a->h + 6.0 * u);
    cairo_stroke(cr);
    format_tick(x, a->xstep, label, sizeof label);
    draw_text(cv, px, a->y0 + a->h + 9.0 * u, 13.0, 0, 0.5, 0.0, label);
  }
  const double y_first = ceil(a->ymin / a->ystep - 1e-9) * a->ystep;
  for (double y = y_first; y <= a->ymax + 1e-9 * a->ystep; y += a->ystep) {
    const double py = axes_py(a, y);
    set_colour(cr, colour_grid);
    cairo_move_to(cr, a->x0, py);
    cairo_line_to(cr, a->x0 + a->w, py);
    cairo_stroke(cr);
    set_colour(cr, colour_ink);
    cairo_move_to(cr, a->x0, py);
    cairo_line_to(cr, a->x0 - 6.0 * u, py);
    cairo_stroke(cr);
    format_tick(y, a->ystep, label, sizeof label);
    draw_text(cv, a->x0 - 9.0 * u, py, 13.0, 0, 1.0, 0.5, label);
  }
  set_colour(cr, colour_ink);
  cairo_set_line_width(cr, 1.2 * u);
  cairo_rectangle(cr, a->x0, a->y0, a->w, a->h);
  cairo_stroke(cr);

  draw_text(cv, a->x0 + a->w / 2.0, a->y0 + a->h + 34.0 * u, 15.0, 0, 0.5, 0.0, xlabel);
  draw_text_vertical(cv, a->x0 - 62.0 * u, a->y0 + a->h / 2.0, 15.0, ylabel);
}

/* ---- data ------------------------------------------------------------------------------- */

static void draw_polyline(cairo_t *cr, const axes *a, const double *x, const double *y, size_t n) {
  cairo_move_to(cr, axes_px(a, x[0]), axes_py(a, y[0]));
  for (size_t i = 1; i < n; i++)
    cairo_line_to(cr, axes_px(a, x[i]), axes_py(a, y[i]));
  cairo_stroke(cr);
}

/* The vehicle seen from the side: a bar through its centre along the body x axis, at the true
 * on-screen angle (positive Crazyflie pitch = nose up = front end raised), dots at the rotors. */
static void draw_vehicle(const canvas *cv, double px, double py, double pitch_deg, double length_px,
                         rgb colour) {
  cairo_t *cr = cv->cr;
  const double half = 0.5 * length_px * cv->unit;
  const double dx = half * cos(pitch_deg * PLOT_PI / 180.0);
  const double dy = -half * sin(pitch_deg * PLOT_PI / 180.0); /* device y points down */
  set_colour(cr, colour);
  cairo_set_line_width(cr, 1.6 * cv->unit);
  cairo_move_to(cr, px - dx, py - dy);
  cairo_line_to(cr, px + dx, py + dy);
  cairo_stroke(cr);
  cairo_arc(cr, px - dx, py - dy, 2.4 * cv->unit, 0.0, 2.0 * PLOT_PI);
  cairo_fill(cr);
  cairo_arc(cr, px + dx, py + dy, 2.4 * cv->unit, 0.0, 2.0 * PLOT_PI);
  cairo_fill(cr);
}

typedef enum { LEGEND_LINE, LEGEND_VEHICLE } legend_kind;
typedef struct {
  legend_kind kind;
  rgb colour;
  const char *text;
} legend_entry;

/* A boxed legend in the top-right corner of the plot area. */
static void draw_legend(const canvas *cv, const axes *a, const legend_entry *entries, int n) {
  cairo_t *cr = cv->cr;
  const double u = cv->unit;
  double text_w = 0.0;
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 13.0 * u);
  for (int i = 0; i < n; i++) {
    cairo_text_extents_t ext;
    cairo_text_extents(cr, entries[i].text, &ext);
    if (ext.x_advance > text_w) text_w = ext.x_advance;
  }
  const double row_h = 22.0 * u, sample_w = 34.0 * u, pad = 8.0 * u;
  const double box_w = pad + sample_w + pad + text_w + pad;
  const double box_h = pad + n * row_h + pad - 6.0 * u;
  const double bx = a->x0 + a->w - box_w - 10.0 * u, by = a->y0 + 10.0 * u;

  cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.9);
  cairo_rectangle(cr, bx, by, box_w, box_h);
  cairo_fill_preserve(cr);
  set_colour(cr, colour_ink);
  cairo_set_line_width(cr, 0.8 * u);
  cairo_stroke(cr);
  for (int i = 0; i < n; i++) {
    const double cy = by + pad + (i + 0.5) * row_h - 3.0 * u;
    const double sx = bx + pad;
    if (entries[i].kind == LEGEND_VEHICLE) {
      draw_vehicle(cv, sx + sample_w / 2.0, cy, 0.0, sample_w / u * 0.8, entries[i].colour);
    } else {
      set_colour(cr, entries[i].colour);
      cairo_set_line_width(cr, 2.4 * u);
      cairo_move_to(cr, sx, cy);
      cairo_line_to(cr, sx + sample_w, cy);
      cairo_stroke(cr);
    }
    set_colour(cr, colour_ink);
    draw_text(cv, sx + sample_w + pad, cy, 13.0, 0, 0.0, 0.5, entries[i].text);
  }
}

static void clip_to(cairo_t *cr, const axes *a) {
  cairo_save(cr);
  cairo_rectangle(cr, a->x0, a->y0, a->w, a->h);
  cairo_clip(cr);
}

/* Numbers the places the vehicle is sent to, in order, as the paper's Fig. 3b does: 1 is the
 * start, then every set point the command jumps to (a move of more than 0.25 m between rows;
 * a set point moving smoothly along a path gets no numbers). Visits of the same place share
 * one label, "2,4". */
#define WAYPOINT_JUMP_M 0.25
#define WAYPOINT_MAX 24
static void draw_waypoint_labels(const canvas *cv, const axes *a, const paper_plot_series *s) {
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
  set_colour(cv->cr, colour_setpoint);
  for (int k = 0; k < n_places; k++) {
    const double px = axes_px(a, wx[k]), py = axes_py(a, wz[k]);
    /* labels lean into the plot so that the edge never cuts them */
    const double halign = px > a->x0 + 0.5 * a->w ? 1.0 : 0.0;
    const double nudge = (halign > 0.5 ? -6.0 : 6.0) * cv->unit;
    draw_text(cv, px + nudge, py - 6.0 * cv->unit, 18.0, 1, halign, 1.0, label[k]);
  }
}

/* A panel's plotting area inside its box: room for the tick labels left and below. */
static axes panel_axes(double u, double left, double top, double width, double height) {
  axes a = {
      left + 90.0 * u, top + 40.0 * u, width - 120.0 * u, height - 115.0 * u, 0, 0, 0, 0, 0, 0};
  return a;
}

/* Panel (a): x-z paths and vehicle bars. */
static void draw_path_panel(const canvas *cv, const paper_plot_series *s,
                            const paper_plot_style *st, double left, double top, double width,
                            double height) {
  cairo_t *cr = cv->cr;
  const double u = cv->unit;
  axes a = panel_axes(u, left, top, width, height);
  double xlo = s->wb_x_m[0], xhi = xlo, zlo = s->wb_z_m[0], zhi = zlo;
  range_of(s->wb_x_m, s->n_rows, &xlo, &xhi);
  range_of(s->ode_x_m, s->n_rows, &xlo, &xhi);
  range_of(s->setpoint_x_m, s->n_rows, &xlo, &xhi);
  range_of(s->wb_z_m, s->n_rows, &zlo, &zhi);
  range_of(s->ode_z_m, s->n_rows, &zlo, &zhi);
  range_of(s->setpoint_z_m, s->n_rows, &zlo, &zhi);
  /* room at the top for the legend */
  axes_fit(&a, xlo, xhi, zlo, zhi + 0.22 * (zhi - zlo + 1e-3), 10, 8);

  draw_text(cv, a.x0, top + 14.0 * u, 16.0, 1, 0.0, 0.5, "(a) path in the x-z plane");
  draw_axes(cv, &a, "x [m]", "z [m]");

  clip_to(cr, &a);
  set_colour(cr, colour_setpoint);
  cairo_set_line_width(cr, 2.2 * u);
  draw_polyline(cr, &a, s->setpoint_x_m, s->setpoint_z_m, s->n_rows);
  cairo_set_line_width(cr, 1.0 * u);
  set_colour(cr, colour_wb);
  draw_polyline(cr, &a, s->wb_x_m, s->wb_z_m, s->n_rows);
  set_colour(cr, colour_ode);
  draw_polyline(cr, &a, s->ode_x_m, s->ode_z_m, s->n_rows);
  const size_t every = st->bar_every_rows > 0 ? st->bar_every_rows : 1;
  for (size_t i = 0; i < s->n_rows; i += every) {
    draw_vehicle(cv, axes_px(&a, s->wb_x_m[i]), axes_py(&a, s->wb_z_m[i]), s->wb_pitch_deg[i],
                 st->bar_length_px, colour_wb);
    draw_vehicle(cv, axes_px(&a, s->ode_x_m[i]), axes_py(&a, s->ode_z_m[i]), s->ode_pitch_deg[i],
                 st->bar_length_px, colour_ode);
  }
  draw_waypoint_labels(cv, &a, s);
  cairo_restore(cr);

  char every_text[64];
  snprintf(every_text, sizeof every_text, "vehicle every %zu rows", every);
  const legend_entry legend[] = {
      {LEGEND_LINE, colour_setpoint, "commanded set point"},
      {LEGEND_VEHICLE, colour_wb, st->label_wb ? st->label_wb : ""},
      {LEGEND_VEHICLE, colour_ode, st->label_ode ? st->label_ode : ""},
  };
  draw_legend(cv, &a, legend, 3);
  set_colour(cr, colour_ink);
  draw_text(cv, a.x0 + a.w, top + 14.0 * u, 12.0, 0, 1.0, 0.5, every_text);
}

/* Panel (b): pitch against time. */
static void draw_pitch_panel(const canvas *cv, const paper_plot_series *s,
                             const paper_plot_style *st, double left, double top, double width,
                             double height) {
  cairo_t *cr = cv->cr;
  const double u = cv->unit;
  axes a = panel_axes(u, left, top, width, height);
  double tlo = s->time_s[0], thi = tlo, plo = s->wb_pitch_deg[0], phi = plo;
  range_of(s->time_s, s->n_rows, &tlo, &thi);
  range_of(s->wb_pitch_deg, s->n_rows, &plo, &phi);
  range_of(s->ode_pitch_deg, s->n_rows, &plo, &phi);
  axes_fit(&a, tlo, thi, plo, phi + 0.22 * (phi - plo + 1e-3), 10, 8);

  draw_text(cv, a.x0, top + 14.0 * u, 16.0, 1, 0.0, 0.5, "(b) pitch");
  draw_axes(cv, &a, "time [s]", "pitch [deg]  (positive = nose up)");

  clip_to(cr, &a);
  if (a.ymin < 0.0 && a.ymax > 0.0) {
    set_colour(cr, colour_ink);
    cairo_set_line_width(cr, 0.8 * u);
    cairo_move_to(cr, a.x0, axes_py(&a, 0.0));
    cairo_line_to(cr, a.x0 + a.w, axes_py(&a, 0.0));
    cairo_stroke(cr);
  }
  cairo_set_line_width(cr, 1.8 * u);
  set_colour(cr, colour_wb);
  draw_polyline(cr, &a, s->time_s, s->wb_pitch_deg, s->n_rows);
  set_colour(cr, colour_ode);
  draw_polyline(cr, &a, s->time_s, s->ode_pitch_deg, s->n_rows);
  cairo_restore(cr);

  const legend_entry legend[] = {
      {LEGEND_LINE, colour_wb, st->label_wb ? st->label_wb : ""},
      {LEGEND_LINE, colour_ode, st->label_ode ? st->label_ode : ""},
  };
  draw_legend(cv, &a, legend, 2);
}

static double xz_distance(const double *x, const double *z, const paper_plot_series *s, size_t i) {
  return hypot(x[i] - s->setpoint_x_m[i], z[i] - s->setpoint_z_m[i]);
}

/* Panel (b), alternative: each run's x-z distance to the commanded position against time. */
static void draw_error_panel(const canvas *cv, const paper_plot_series *s,
                             const paper_plot_style *st, double left, double top, double width,
                             double height) {
  cairo_t *cr = cv->cr;
  const double u = cv->unit;
  axes a = panel_axes(u, left, top, width, height);
  double tlo = s->time_s[0], thi = tlo, elo = 0.0, ehi = 0.0;
  range_of(s->time_s, s->n_rows, &tlo, &thi);
  for (size_t i = 0; i < s->n_rows; i++) {
    const double e[2] = {xz_distance(s->wb_x_m, s->wb_z_m, s, i),
                         xz_distance(s->ode_x_m, s->ode_z_m, s, i)};
    range_of(e, 2, &elo, &ehi);
  }
  axes_fit(&a, tlo, thi, elo, ehi + 0.22 * (ehi - elo + 1e-3), 10, 8);

  draw_text(cv, a.x0, top + 14.0 * u, 16.0, 1, 0.0, 0.5, "(b) distance to the set point");
  draw_axes(cv, &a, "time [s]", "|(x, z) - set point| [m]");

  clip_to(cr, &a);
  cairo_set_line_width(cr, 1.8 * u);
  const double *xs[2] = {s->wb_x_m, s->ode_x_m}, *zs[2] = {s->wb_z_m, s->ode_z_m};
  const rgb colours[2] = {colour_wb, colour_ode};
  for (int k = 0; k < 2; k++) {
    set_colour(cr, colours[k]);
    cairo_move_to(cr, axes_px(&a, s->time_s[0]), axes_py(&a, xz_distance(xs[k], zs[k], s, 0)));
    for (size_t i = 1; i < s->n_rows; i++)
      cairo_line_to(cr, axes_px(&a, s->time_s[i]), axes_py(&a, xz_distance(xs[k], zs[k], s, i)));
    cairo_stroke(cr);
  }
  cairo_restore(cr);

  const legend_entry legend[] = {
      {LEGEND_LINE, colour_wb, st->label_wb ? st->label_wb : ""},
      {LEGEND_LINE, colour_ode, st->label_ode ? st->label_ode : ""},
  };
  draw_legend(cv, &a, legend, 2);
}

static void draw_figure(cairo_t *cr, const paper_plot_series *s, const paper_plot_style *st) {
  const double w = st->width_px, h = st->height_px;
  const canvas cv = {cr, h / DESIGN_HEIGHT_PX};
  cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
  cairo_paint(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  set_colour(cr, colour_ink);
  draw_text(&cv, w / 2.0, 26.0 * cv.unit, 20.0, 1, 0.5, 0.5, st->title ? st->title : "");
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
    set_err(err, err_size, "plot needs at least 2 rows, got %zu", s->n_rows);
    return 0;
  }
  for (size_t c = 0; c < sizeof cols / sizeof cols[0]; c++) {
    if (cols[c] == NULL) {
      set_err(err, err_size, "plot series column %zu is NULL", c);
      return 0;
    }
    for (size_t i = 0; i < s->n_rows; i++) {
      if (!isfinite(cols[c][i])) {
        set_err(err, err_size, "plot series column %zu row %zu is not finite", c, i);
        return 0;
      }
    }
  }
  return 1;
}

static int finish_surface(cairo_surface_t *surface, cairo_t *cr, const char *path, char *err,
                          size_t err_size) {
  cairo_status_t status = cairo_status(cr);
  cairo_destroy(cr);
  if (status == CAIRO_STATUS_SUCCESS) {
    cairo_surface_finish(surface); /* flushes the SVG file */
    status = cairo_surface_status(surface);
  }
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    set_err(err, err_size, "%s: %s", path, cairo_status_to_string(status));
    return -1;
  }
  return 0;
}

int paper_plot_write(const paper_plot_series *series, const paper_plot_style *style,
                     const char *path_base, char *err, size_t err_size) {
  if (series == NULL || style == NULL || path_base == NULL) {
    set_err(err, err_size, "paper_plot_write: NULL argument");
    return -1;
  }
  if (style->width_px < 200 || style->height_px < 100) {
    set_err(err, err_size, "plot size %dx%d is too small", style->width_px, style->height_px);
    return -1;
  }
  if (!series_valid(series, err, err_size)) return -1;

  char path[4096];
  if (snprintf(path, sizeof path, "%s.png", path_base) >= (int)sizeof path) {
    set_err(err, err_size, "path too long: %s", path_base);
    return -1;
  }
  cairo_surface_t *png =
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, style->width_px, style->height_px);
  cairo_t *cr = cairo_create(png);
  draw_figure(cr, series, style);
  cairo_status_t status = cairo_status(cr);
  if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_write_to_png(png, path);
  if (status != CAIRO_STATUS_SUCCESS) {
    cairo_destroy(cr);
    cairo_surface_destroy(png);
    set_err(err, err_size, "%s: %s", path, cairo_status_to_string(status));
    return -1;
  }
  if (finish_surface(png, cr, path, err, err_size) != 0) return -1;

  snprintf(path, sizeof path, "%s.svg", path_base);
  cairo_surface_t *svg = cairo_svg_surface_create(path, style->width_px, style->height_px);
  cr = cairo_create(svg);
  draw_figure(cr, series, style);
  return finish_surface(svg, cr, path, err, err_size);
}

void paper_plot_release_static_data(void) {
  cairo_debug_reset_static_data();
  FcFini();
}
