/* paper_plot: figures in the style of the paper's Fig. 3 (white-box vs ODE), drawn with cairo.
 *
 * One figure per trajectory, two panels:
 *   (a) the x-z path of both models over the commanded path (green); every N rows the vehicle
 *       is drawn as a short bar at its pitch (grey: white-box, magenta: ODE);
 *   (b) pitch [deg] against time [s] for both models, or (style.panel_b) each model's x-z
 *       distance to the commanded position [m] against time.
 * paper_plot_write renders the figure twice, as PNG and as SVG. */
#ifndef PAPER_PLOT_H
#define PAPER_PLOT_H

#include <stddef.h>

/* Per-row arrays, all of n_rows entries. Pitch in the Crazyflie sign (positive = nose up). */
typedef struct {
  size_t n_rows;
  const double *time_s;
  const double *wb_x_m, *wb_z_m, *wb_pitch_deg;
  const double *ode_x_m, *ode_z_m, *ode_pitch_deg;
  const double *setpoint_x_m, *setpoint_z_m; /* the commanded position at each row */
} paper_plot_series;

/* What panel (b) shows. */
typedef enum {
  PAPER_PLOT_PANEL_PITCH = 0, /* pitch of both runs against time */
  PAPER_PLOT_PANEL_ERROR = 1  /* x-z distance to the commanded position against time */
} paper_plot_panel;

typedef struct {
  const char *title;     /* figure title, e.g. "Line trajectory" */
  const char *label_wb;  /* legend of the wb_* run, "white-box model (Bullet)" by default */
  const char *label_ode; /* legend of the ode_* run, "black-box model (Kooi ODE)" by default */
  int panel_b;           /* paper_plot_panel */
  size_t bar_every_rows; /* vehicle bar every N rows (24 rows = 0.1 s at 240 Hz) */
  double bar_length_px;  /* drawn length of a vehicle bar */
  int width_px;          /* PNG size; the SVG has the same size in points */
  int height_px;
} paper_plot_style;

/* title "white-box vs ODE", the paper's legends, panel (b) pitch, a bar every 24 rows, 26 px
 * bars, 1600 x 760. */
void paper_plot_style_default(paper_plot_style *style);

/* Writes <path_base>.png and <path_base>.svg (the directory must exist). Returns 0, or -1 with
 * a one-line reason in err (may be NULL): invalid series (NULL arrays, fewer than 2 rows,
 * non-finite values), or a cairo error while drawing or writing. */
int paper_plot_write(const paper_plot_series *series, const paper_plot_style *style,
                     const char *path_base, char *err, size_t err_size);

/* Frees cairo's and fontconfig's process-wide caches. Call once at exit, after the last plot
 * (no plotting afterwards); it only keeps leak checkers quiet. */
void paper_plot_release_static_data(void);

#endif
