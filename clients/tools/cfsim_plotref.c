/* cfsim-plotref: renders the paper-style figure of a reference run (developer tool).
 *
 *   cfsim-plotref OUT_DIR [RUN_CSV]
 *
 * RUN_CSV (default: data/reference/reference-line-paper2022.csv) is a line-trajectory run in
 * the reference or the seed-log layout; writes OUT_DIR/line.png and OUT_DIR/line.svg. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "paper_plot.h"
#include "paper_stats.h"
#include "cfs_version.h"

#ifndef CFSIM_PLOTREF_DEFAULT_CSV
#define CFSIM_PLOTREF_DEFAULT_CSV "reference-line-paper2022.csv"
#endif

/* The line trajectory's set point at trajectory tick i (docs/model/paper-2022.md section 7): it
 * jumps between (-3, 1) for i mod 230 in 0..115 and (+3, 1) otherwise. */
static void line_setpoint(long tick, double *x_m, double *z_m) {
  *x_m = (tick % 230 <= 115) ? -3.0 : 3.0;
  *z_m = 1.0;
}

static void usage(FILE *out) {
  fprintf(out, "usage: cfsim-plotref OUT_DIR [RUN_CSV]\n"
               "  Plots the line trajectory's reference run (RUN_CSV) into OUT_DIR.\n");
}

int main(int argc, char **argv) {
  int standard = cfs_version_standard_options(argc, argv, "cfsim-plotref", usage);
  if (standard >= 0) return standard;
  if (argc < 2 || argc > 3) {
    usage(stderr);
    return 2;
  }
  const char *out_dir = argv[1];
  const char *csv = argc == 3 ? argv[2] : CFSIM_PLOTREF_DEFAULT_CSV;
  if (mkdir(out_dir, 0777) != 0 && errno != EEXIST) {
    fprintf(stderr, "cfsim-plotref: %s: %s\n", out_dir, strerror(errno));
    return 1;
  }

  char err[512];
  paper_stats_run run;
  if (paper_stats_run_load(csv, &run, err, sizeof err) != 0) {
    fprintf(stderr, "cfsim-plotref: %s\n", err);
    return 1;
  }
  double *sp_x = malloc(run.n_rows * sizeof *sp_x);
  double *sp_z = malloc(run.n_rows * sizeof *sp_z);
  if (sp_x == NULL || sp_z == NULL) {
    fprintf(stderr, "cfsim-plotref: out of memory\n");
    free(sp_x);
    free(sp_z);
    paper_stats_run_free(&run);
    return 1;
  }
  for (size_t r = 0; r < run.n_rows; r++) {
    /* the latest 48 Hz trajectory tick at or before the row time */
    line_setpoint((long)(run.time_s[r] * 48.0 + 1e-6), &sp_x[r], &sp_z[r]);
  }

  const paper_plot_series series = {
      .n_rows = run.n_rows,
      .time_s = run.time_s,
      .wb_x_m = run.wb[PAPER_STATS_X],
      .wb_z_m = run.wb[PAPER_STATS_Z],
      .wb_pitch_deg = run.wb[PAPER_STATS_PITCH],
      .ode_x_m = run.ode[PAPER_STATS_X],
      .ode_z_m = run.ode[PAPER_STATS_Z],
      .ode_pitch_deg = run.ode[PAPER_STATS_PITCH],
      .setpoint_x_m = sp_x,
      .setpoint_z_m = sp_z,
  };
  paper_plot_style style;
  paper_plot_style_default(&style);
  style.title = "Line trajectory: white-box vs ODE (reference run, Table IV configuration)";

  char base[4096];
  int status = 0;
  if (snprintf(base, sizeof base, "%s/line", out_dir) >= (int)sizeof base) {
    fprintf(stderr, "cfsim-plotref: output path too long\n");
    status = 1;
  } else if (paper_plot_write(&series, &style, base, err, sizeof err) != 0) {
    fprintf(stderr, "cfsim-plotref: %s\n", err);
    status = 1;
  } else {
    printf("wrote %s.png and %s.svg (%zu rows)\n", base, base, run.n_rows);
  }
  free(sp_x);
  free(sp_z);
  paper_stats_run_free(&run);
  paper_plot_release_static_data();
  return status;
}
