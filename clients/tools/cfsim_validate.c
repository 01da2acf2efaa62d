/* cfsim-validate: `./cfsim validate [--out DIR] [--jobs N] [--check]`, the paper's validation.
 *
 * Runs the four paper trajectories with the white-box and the ODE object, and the Table VII
 * white-box run (paper/lemniscate-33g), each with cfsim-launch --isolate into DIR/runs/<name>/,
 * at most N at a time. Then for each paper table it prints the WB - ODE statistics of x, z and
 * pitch at the paper's printed digits beside the paper's own figures (paper-tables.csv), with a
 * mark where they differ, and the largest |ODE pitch|. It writes
 *   DIR/tables.csv        trajectory,quantity,max_signed,mean_abs,std_abs (full precision)
 *   DIR/<traj>.csv        both runs row by row, the layout of reference-line-paper2022.csv
 *   DIR/<traj>.png, .svg  Fig. 3 style plots over the white-box run's set points
 * Exit status: 0; 1 if a run or an output failed, or with --check if a figure differs from the
 * paper at its printed digits; 2 for bad usage; 128 + signal when interrupted. */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "paper_plot.h"
#include "paper_stats.h"
#include "run_compare.h"
#include "validate_runner.h"
#include "cfs_version.h"

#define ME "cfsim validate"

#ifndef CFSIM_PAPER_TABLES_CSV
#define CFSIM_PAPER_TABLES_CSV "paper-tables.csv"
#endif

/* One cfsim-launch run. In launch order: the longest first, so that the last runs to finish are
 * short ones and the parallel slots stay busy. */
typedef struct {
  const char *name;     /* run directory under DIR/runs */
  const char *scenario; /* built-in scenario */
  const char *set;      /* one --set override, or NULL */
} validate_run;

enum {
  RUN_RECTANGLE_WB,
  RUN_LEMNISCATE_WB,
  RUN_LEMNISCATE_33G_WB,
  RUN_LINE_WB,
  RUN_TRIANGLE_WB,
  RUN_RECTANGLE_ODE,
  RUN_LEMNISCATE_ODE,
  RUN_LINE_ODE,
  RUN_TRIANGLE_ODE,
  RUN_COUNT
};

static const validate_run runs[RUN_COUNT] = {
    [RUN_RECTANGLE_WB] = {"rectangle-whitebox", "paper/rectangle", NULL},
    [RUN_LEMNISCATE_WB] = {"lemniscate-whitebox", "paper/lemniscate", NULL},
    [RUN_LEMNISCATE_33G_WB] = {"lemniscate-33g-whitebox", "paper/lemniscate-33g", NULL},
    [RUN_LINE_WB] = {"line-whitebox", "paper/line", NULL},
    [RUN_TRIANGLE_WB] = {"triangle-whitebox", "paper/triangle", NULL},
    [RUN_RECTANGLE_ODE] = {"rectangle-ode", "paper/rectangle", "object=ode"},
    [RUN_LEMNISCATE_ODE] = {"lemniscate-ode", "paper/lemniscate", "object=ode"},
    [RUN_LINE_ODE] = {"line-ode", "paper/line", "object=ode"},
    [RUN_TRIANGLE_ODE] = {"triangle-ode", "paper/triangle", "object=ode"},
};

/* One paper table: a white-box run against an ODE run. */
typedef struct {
  const char *table;      /* "III" .. "VII", as in paper-tables.csv */
  const char *trajectory; /* paper-tables.csv trajectory; also the output file name */
  const char *title;      /* plot title */
  int wb_run, ode_run;
} validate_table;

#define TABLE_COUNT 5
static const validate_table tables[TABLE_COUNT] = {
    {"III", "lemniscate", "Lemniscate (Table III): white-box vs ODE", RUN_LEMNISCATE_WB,
     RUN_LEMNISCATE_ODE},
    {"IV", "line", "Line (Table IV): white-box vs ODE", RUN_LINE_WB, RUN_LINE_ODE},
    {"V", "triangle", "Triangle (Table V): white-box vs ODE", RUN_TRIANGLE_WB, RUN_TRIANGLE_ODE},
    {"VI", "rectangle", "Rectangle (Table VI): white-box vs ODE", RUN_RECTANGLE_WB,
     RUN_RECTANGLE_ODE},
    {"VII", "lemniscate-33g", "Lemniscate, 33.03 g white-box (Table VII): white-box vs ODE",
     RUN_LEMNISCATE_33G_WB, RUN_LEMNISCATE_ODE},
};

/* What the comparison with the paper found. */
typedef struct {
  int figures, figures_equal;    /* the 9 statistics of each table */
  int pitch_maxima, pitch_equal; /* the max |ODE pitch| of Tables III-VI */
  int row_counts, rows_equal;    /* run lengths against the paper's */
  int tables_missing;            /* tables whose runs or paper rows are missing */
} validate_check;

typedef struct {
  const char *out_dir;
  const char *paper_tables;
  int jobs;
  int check;
} validate_options;

static void usage(FILE *out) {
  fprintf(out,
          "usage: %s [--out DIR] [--jobs N] [--check] [--paper-tables FILE]\n"
          "  Runs the paper trajectories with both objects and prints Tables III-VII.\n"
          "  --out DIR            output directory (default out/validate)\n"
          "  --jobs N             runs at a time (default 2)\n"
          "  --check              exit 1 if any figure differs from the paper at its digits\n"
          "  --paper-tables FILE  the paper's figures (default %s)\n",
          cfs_version_command("cfsim-validate"), CFSIM_PAPER_TABLES_CSV);
}

/* ---- running ------------------------------------------------------------------------------ */

typedef struct {
  char dir[PATH_MAX];
  char log[PATH_MAX];
  char set[64];
} run_paths;

/* Runs every run; 0 when all completed, 1 when some failed, -1 when interrupted (*signal). */
static int run_all(const validate_options *opt, const char *launcher, validate_job *jobs,
                   run_paths *paths, double *wall_s, int *signal_number) {
  for (int r = 0; r < RUN_COUNT; r++) {
    run_paths *p = &paths[r];
    validate_job *job = &jobs[r];
    memset(job, 0, sizeof *job);
    if (validate_runner_run_dir(ME, opt->out_dir, runs[r].name, p->dir, sizeof p->dir, p->log,
                                sizeof p->log) != 0)
      return 1;
    int a = 0;
    job->name = runs[r].name;
    job->log_path = p->log;
    job->argv[a++] = launcher;
    job->argv[a++] = runs[r].scenario;
    job->argv[a++] = "--out";
    job->argv[a++] = p->dir;
    job->argv[a++] = "--isolate";
    if (runs[r].set != NULL) {
      snprintf(p->set, sizeof p->set, "%s", runs[r].set);
      job->argv[a++] = "--set";
      job->argv[a++] = p->set;
    }
    job->argv[a] = NULL;
  }
  fprintf(stderr, ME ": %d runs, %d at a time, into %s/runs\n", RUN_COUNT, opt->jobs, opt->out_dir);
  const double start = validate_runner_now_s();
  int rc =
      validate_runner_run(jobs, RUN_COUNT, opt->jobs, validate_runner_report, ME, signal_number);
  *wall_s = validate_runner_now_s() - start;
  if (rc != 0) return -1;
  for (int r = 0; r < RUN_COUNT; r++)
    if (jobs[r].state != VALIDATE_JOB_OK) return 1;
  return 0;
}

/* ---- outputs ------------------------------------------------------------------------------ */

/* Both runs row by row, in the layout of reference-line-paper2022.csv. */
static int write_rows_csv(const char *path, const cfs_export_rows *wb, const cfs_export_rows *ode) {
  FILE *f = validate_runner_create(ME, path);
  if (f == NULL) return -1;
  fprintf(f, "time_s,wb_x,wb_y,wb_z,wb_roll_deg,wb_pitch_deg,wb_yaw_deg,"
             "ode_x,ode_y,ode_z,ode_roll_deg,ode_pitch_deg,ode_yaw_deg\n");
  for (size_t i = 0; i < wb->rows; i++) {
    fprintf(f, "%.17g", wb->time_s[i]);
    const cfs_export_rows *run[2] = {wb, ode};
    for (int k = 0; k < 2; k++)
      fprintf(f, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", run[k]->x[i], run[k]->y[i], run[k]->z[i],
              run[k]->roll_deg[i], run[k]->pitch_deg[i], run[k]->yaw_deg[i]);
    fputc('\n', f);
  }
  return validate_runner_close(ME, f, path);
}

/* The commanded path for the plot: the white-box run's set points, the rows before its first
 * set point (if any) shown at that first one. */
static int plot_table(const validate_table *t, const char *base, const cfs_export_rows *wb,
                      const cfs_export_rows *ode) {
  if (!wb->has_target) {
    fprintf(stderr, ME ": %s: the white-box run logged no set point target_pos_m to plot\n",
            t->trajectory);
    return -1;
  }
  size_t first = 0;
  while (first < wb->rows && !(isfinite(wb->target_x[first]) && isfinite(wb->target_z[first])))
    first++;
  double *sp = malloc(2 * wb->rows * sizeof *sp);
  if (sp == NULL || first == wb->rows) {
    free(sp);
    fprintf(stderr, ME ": %s: no usable set point to plot\n", t->trajectory);
    return -1;
  }
  for (size_t i = 0; i < wb->rows; i++) {
    const size_t j = i < first ? first : i;
    sp[i] = wb->target_x[j];
    sp[wb->rows + i] = wb->target_z[j];
  }
  const paper_plot_series series = {
      .n_rows = wb->rows,
      .time_s = wb->time_s,
      .wb_x_m = wb->x,
      .wb_z_m = wb->z,
      .wb_pitch_deg = wb->pitch_deg,
      .ode_x_m = ode->x,
      .ode_z_m = ode->z,
      .ode_pitch_deg = ode->pitch_deg,
      .setpoint_x_m = sp,
      .setpoint_z_m = sp + wb->rows,
  };
  paper_plot_style style;
  paper_plot_style_default(&style);
  style.title = t->title;
  char err[512];
  int rc = paper_plot_write(&series, &style, base, err, sizeof err);
  if (rc != 0) fprintf(stderr, ME ": plot %s: %s\n", base, err);
  free(sp);
  return rc;
}

/* ---- the paper's tables ------------------------------------------------------------------- */

/* "value" at the paper's digits, marked "*" when it differs from the paper's; 1 if equal. */
static int paper_cell(double value, double paper, int paper_known, char *cell, size_t size) {
  char mine[32], theirs[32];
  if (paper_stats_format_paper(value, mine, sizeof mine) != 0) snprintf(mine, sizeof mine, "?");
  if (!paper_known) {
    snprintf(cell, size, "%-8s (-)", mine);
    return 0;
  }
  if (paper_stats_format_paper(paper, theirs, sizeof theirs) != 0)
    snprintf(theirs, sizeof theirs, "?");
  const int equal = strcmp(mine, theirs) == 0;
  char paren[40];
  snprintf(paren, sizeof paren, "(%s)", theirs);
  snprintf(cell, size, "%-8s%s%s", mine, equal ? " " : "*", paren);
  return equal;
}

static void print_table(const validate_table *t, const run_compare_result *r,
                        const paper_stats_table_row *const paper[PAPER_STATS_NQUANTITY],
                        long paper_rows, validate_check *check) {
  printf("\nTable %s  %s: white-box - ODE over %zu rows", t->table, t->trajectory, r->rows);
  if (paper_rows > 0 && (size_t)paper_rows != r->rows)
    printf("  * the paper's run has %ld rows", paper_rows);
  printf("\n  %-12s %-19s %-19s %s\n", "", "max error", "mean error", "std");
  if (paper_rows > 0) {
    check->row_counts++;
    check->rows_equal += (size_t)paper_rows == r->rows;
  }
  for (int q = 0; q < PAPER_STATS_NQUANTITY; q++) {
    char label[32];
    snprintf(label, sizeof label, "%s [%s]", paper_stats_quantity_name(q),
             paper_stats_quantity_unit(q));
    const paper_stats_error *mine = &r->error[q];
    const paper_stats_error *theirs = paper[q] ? &paper[q]->error : NULL;
    const double values[3] = {mine->max_signed, mine->mean_abs, mine->std_abs};
    const double paper_values[3] = {theirs ? theirs->max_signed : NAN,
                                    theirs ? theirs->mean_abs : NAN,
                                    theirs ? theirs->std_abs : NAN};
    printf("  %-12s", label);
    for (int k = 0; k < 3; k++) {
      char cell[64];
      check->figures++;
      check->figures_equal +=
          paper_cell(values[k], paper_values[k], theirs != NULL, cell, sizeof cell);
      printf(k < 2 ? " %-19s" : " %s", cell);
    }
    printf("\n");
  }
  const double paper_pitch =
      paper[PAPER_STATS_Q_PITCH] ? paper[PAPER_STATS_Q_PITCH]->ode_max_abs_pitch_deg : NAN;
  char mine[32], theirs[32];
  snprintf(mine, sizeof mine, "%.2f", r->max_abs_pitch_deg[1]);
  if (isfinite(paper_pitch)) {
    snprintf(theirs, sizeof theirs, "%.2f", paper_pitch);
    const int equal = strcmp(mine, theirs) == 0;
    check->pitch_maxima++;
    check->pitch_equal += equal;
    printf("  max |ODE pitch| %s%s(%s) deg\n", mine, equal ? " " : "*", theirs);
  } else {
    printf("  max |ODE pitch| %s deg; max |white-box pitch| %.2f deg\n", mine,
           r->max_abs_pitch_deg[0]);
  }
}

/* Loads, compares, prints and writes the outputs of one table. 0, or -1 if anything failed. */
static int process_table(const validate_options *opt, const validate_table *t,
                         const run_paths *paths, const paper_stats_table_row *paper_rows,
                         size_t n_paper_rows, FILE *tables_csv, validate_check *check) {
  char err[2048];
  cfs_export_rows wb, ode;
  if (run_compare_load(paths[t->wb_run].dir, &wb, err, sizeof err) != 0) {
    fprintf(stderr, ME ": Table %s: %s\n", t->table, err);
    return -1;
  }
  if (run_compare_load(paths[t->ode_run].dir, &ode, err, sizeof err) != 0) {
    fprintf(stderr, ME ": Table %s: %s\n", t->table, err);
    cfs_export_rows_free(&wb);
    return -1;
  }
  int rc = 0;
  run_compare_result r;
  if (run_compare_rows(&wb, runs[t->wb_run].name, &ode, runs[t->ode_run].name, &r, err,
                       sizeof err) != 0) {
    fprintf(stderr, ME ": Table %s: %s\n", t->table, err);
    rc = -1;
  }
  if (rc == 0) {
    const paper_stats_table_row *paper[PAPER_STATS_NQUANTITY];
    long paper_run_rows = 0;
    int paper_complete = 1;
    for (int q = 0; q < PAPER_STATS_NQUANTITY; q++) {
      paper[q] = paper_stats_tables_find(paper_rows, n_paper_rows, t->table, q);
      if (paper[q] != NULL)
        paper_run_rows = paper[q]->rows;
      else
        paper_complete = 0;
    }
    if (!paper_complete) check->tables_missing++;
    print_table(t, &r, paper, paper_run_rows, check);
    for (int q = 0; q < PAPER_STATS_NQUANTITY; q++)
      fprintf(tables_csv, "%s,%s,%.17g,%.17g,%.17g\n", t->trajectory, paper_stats_quantity_name(q),
              r.error[q].max_signed, r.error[q].mean_abs, r.error[q].std_abs);

    char base[PATH_MAX], csv[PATH_MAX + 8];
    snprintf(base, sizeof base, "%s/%s", opt->out_dir, t->trajectory);
    snprintf(csv, sizeof csv, "%s.csv", base);
    if (write_rows_csv(csv, &wb, &ode) != 0) rc = -1;
    if (plot_table(t, base, &wb, &ode) != 0) rc = -1;
  }
  cfs_export_rows_free(&wb);
  cfs_export_rows_free(&ode);
  return rc;
}

/* ---- main --------------------------------------------------------------------------------- */

static int parse_options(int argc, char **argv, validate_options *opt) {
  opt->out_dir = "out/validate";
  opt->paper_tables = CFSIM_PAPER_TABLES_CSV;
  opt->jobs = 2;
  opt->check = 0;
  static const struct option long_opts[] = {
      {"out", required_argument, 0, 'o'}, {"jobs", required_argument, 0, 'j'},
      {"check", no_argument, 0, 'c'},     {"paper-tables", required_argument, 0, 'p'},
      {"help", no_argument, 0, 'h'},      {0, 0, 0, 0}};
  int c;
  while ((c = getopt_long(argc, argv, "", long_opts, NULL)) != -1) {
    switch (c) {
    case 'o':
      opt->out_dir = optarg;
      break;
    case 'p':
      opt->paper_tables = optarg;
      break;
    case 'c':
      opt->check = 1;
      break;
    case 'j': {
      char *end;
      long n = strtol(optarg, &end, 10);
      if (*end != '\0' || n < 1 || n > RUN_COUNT) {
        fprintf(stderr, ME ": --jobs wants a number from 1 to %d, not '%s'\n", RUN_COUNT, optarg);
        return -1;
      }
      opt->jobs = (int)n;
      break;
    }
    case 'h':
      usage(stdout);
      exit(0);
    default:
      usage(stderr);
      return -1;
    }
  }
  if (optind != argc) {
    usage(stderr);
    return -1;
  }
  return 0;
}

int main(int argc, char **argv) {
  /* -h, --help and --version, the same in every cfsim program */
  int standard = cfs_version_standard_options(argc, argv, "cfsim-validate", usage);
  if (standard >= 0) return standard;
  validate_options opt;
  if (parse_options(argc, argv, &opt) != 0) return 2;

  /* the paper's figures first: no point in minutes of runs if they cannot be compared */
  paper_stats_table_row paper_rows[32];
  size_t n_paper_rows = 0;
  char err[1024];
  if (paper_stats_tables_load(opt.paper_tables, paper_rows, 32, &n_paper_rows, err, sizeof err) !=
      0) {
    fprintf(stderr, ME ": %s\n", err);
    return 1;
  }
  char launcher[PATH_MAX];
  if (validate_runner_sibling("cfsim-launch", launcher, sizeof launcher) != 0) {
    fprintf(stderr, ME ": cfsim-launch not found beside this program (%s)\n", launcher);
    return 1;
  }
  if (validate_runner_mkdirs(opt.out_dir) != 0) {
    fprintf(stderr, ME ": cannot create %s: %s\n", opt.out_dir, strerror(errno));
    return 1;
  }

  static validate_job jobs[RUN_COUNT];
  static run_paths paths[RUN_COUNT];
  double wall_s = 0.0;
  int signal_number = 0;
  const int ran = run_all(&opt, launcher, jobs, paths, &wall_s, &signal_number);
  if (ran < 0) {
    fprintf(stderr, ME ": interrupted by signal %d; runs stopped\n", signal_number);
    return 128 + signal_number;
  }
  double sum_s = 0.0;
  for (int r = 0; r < RUN_COUNT; r++)
    sum_s += jobs[r].wall_s;

  char tables_path[PATH_MAX + 16];
  snprintf(tables_path, sizeof tables_path, "%s/tables.csv", opt.out_dir);
  FILE *tables_csv = validate_runner_create(ME, tables_path);
  if (tables_csv == NULL) return 1;
  fprintf(tables_csv, "trajectory,quantity,max_signed,mean_abs,std_abs\n");

  printf("Paper validation: white-box - ODE, each figure at the paper's printed digits with the "
         "paper's\nvalue in brackets; * marks a figure that differs from the paper.\n");
  validate_check check = {0};
  int failed_tables = 0;
  for (int t = 0; t < TABLE_COUNT; t++) {
    const validate_table *table = &tables[t];
    if (jobs[table->wb_run].state != VALIDATE_JOB_OK ||
        jobs[table->ode_run].state != VALIDATE_JOB_OK) {
      printf("\nTable %s  %s: not available, a run failed\n", table->table, table->trajectory);
      failed_tables++;
      continue;
    }
    if (process_table(&opt, table, paths, paper_rows, n_paper_rows, tables_csv, &check) != 0)
      failed_tables++;
  }
  if (validate_runner_close(ME, tables_csv, tables_path) != 0) failed_tables++;
  paper_plot_release_static_data();

  printf("\nPaper parity: %d of %d figures, %d of %d max |ODE pitch|, %d of %d run lengths equal "
         "the paper\n",
         check.figures_equal, check.figures, check.pitch_equal, check.pitch_maxima,
         check.rows_equal, check.row_counts);
  printf("Runs: %d in %.1f s wall, %d at a time (sum of run times %.1f s); outputs in %s\n",
         RUN_COUNT, wall_s, opt.jobs, sum_s, opt.out_dir);
  if (fflush(stdout) != 0) return 1;

  int status = 0;
  if (ran != 0) {
    fprintf(stderr, ME ": failed runs:\n");
    for (int r = 0; r < RUN_COUNT; r++)
      if (jobs[r].state != VALIDATE_JOB_OK)
        fprintf(stderr, "  %s: %s\n", jobs[r].name, jobs[r].reason[0] ? jobs[r].reason : "not run");
    status = 1;
  }
  if (failed_tables > 0) status = 1;
  if (opt.check) {
    const int differs =
        check.figures_equal != check.figures || check.pitch_equal != check.pitch_maxima ||
        check.rows_equal != check.row_counts || check.tables_missing > 0 || failed_tables > 0;
    if (differs) {
      fprintf(stderr, ME ": check failed: the tables differ from the paper (marked *)\n");
      status = 1;
    } else {
      printf("Check passed: every figure equals the paper at its printed digits.\n");
    }
  }
  return status;
}
