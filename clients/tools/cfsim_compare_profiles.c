/* cfsim-compare-profiles: `./cfsim compare --profiles [--out DIR]`, what the paper's
 * simplifications cost.
 *
 * Flies the four paper trajectories (services/scenarios/paper) twice with cfsim-launch --fused:
 * once with the paper-2022 profile, once with profile=cf2firmware and trajectory.client=paper.
 * Both runs have the same agnostic client, the paper's 48 Hz x-z force PID on the paper's set
 * points, so they differ only below it: the firmware's attitude and rate PIDs, power
 * distribution with battery compensation, PWM-to-thrust and motor model, sensor pipeline and
 * complementary estimator against the paper's versions of them. Per trajectory it computes the
 * paper's error statistics (max signed, mean |d|, std |d|, docs/model/paper-2022.md 8) of
 *   each profile - its commanded path: x, z and the x-z distance (m)
 *   cf2firmware - paper2022:           x, z (m), pitch (deg), thrust command (PWM counts)
 * over the 240 Hz rows of vehicle 0, prints one table and writes
 *   DIR/profiles.csv      trajectory,comparison,quantity,unit,max_signed,mean_abs,std_abs
 *   DIR/<traj>.csv        both runs row by row (set point, x, z, pitch, thrust command)
 *   DIR/<traj>.png, .svg  x-z paths over the set points, and the distance to them over time
 * --set K=V goes to the cf2firmware runs only (to switch single parts back, e.g. a firmware
 * parameter); --rows N shortens every run (trajectory.rows). Exit status: 0; 1 if a run or an
 * output failed; 2 for bad usage; 128 + signal when interrupted. */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cfs_log.h"
#include "paper_plot.h"
#include "paper_stats.h"
#include "run_compare.h"
#include "validate_runner.h"
#include "cfs_version.h"

#define ME "cfsim compare --profiles"

enum { PROFILE_PAPER, PROFILE_FIRMWARE, PROFILE_COUNT };
static const char *const profile_names[PROFILE_COUNT] = {"paper2022", "cf2firmware"};
/* The --set arguments that select each profile (the paper scenarios default to paper2022). */
static const char *const profile_sets[PROFILE_COUNT][2] = {
    {NULL, NULL}, {"profile=cf2firmware", "trajectory.client=paper"}};

#define TRAJECTORY_COUNT 4
static const char *const trajectory_names[TRAJECTORY_COUNT] = {"lemniscate", "line", "triangle",
                                                               "rectangle"};

#define MAX_EXTRA_SETS 4

typedef struct {
  const char *out_dir;
  int jobs;
  long rows; /* 0: the scenario's own */
  int only;  /* -1: all trajectories, else the index of the one to run */
  const char *extra_sets[MAX_EXTRA_SETS];
  int n_extra_sets;
} profiles_options;

/* One run and its paths. */
typedef struct {
  int trajectory, profile;
  char name[64];
  char scenario[64];
  char dir[PATH_MAX];
  char log[PATH_MAX];
  char rows_set[48];
} profiles_run;

static void usage(FILE *out) {
  fprintf(out,
          "usage: %s [--out DIR] [--jobs N] [--only TRAJ] [--rows N]\n"
          "                                  [--set K=V]...\n"
          "  Flies the paper trajectories with the paper-2022 and the cf2-firmware profile\n"
          "  (the paper's trajectory client in both) and prints their errors.\n"
          "  --out DIR    output directory (default out/compare-profiles)\n"
          "  --jobs N     runs at a time (default 2)\n"
          "  --only TRAJ  lemniscate, line, triangle or rectangle only\n"
          "  --rows N     run length in 240 Hz rows instead of the scenario's\n"
          "  --set K=V    extra setting of the cf2firmware runs (up to %d)\n",
          cfs_version_command("cfsim-compare-profiles"), MAX_EXTRA_SETS);
}

static int parse_options(int argc, char **argv, profiles_options *opt) {
  static const struct option longs[] = {{"out", required_argument, 0, 'o'},
                                        {"jobs", required_argument, 0, 'j'},
                                        {"only", required_argument, 0, 'n'},
                                        {"rows", required_argument, 0, 'r'},
                                        {"set", required_argument, 0, 's'},
                                        {"help", no_argument, 0, 'h'},
                                        {0, 0, 0, 0}};
  *opt = (profiles_options){.out_dir = "out/compare-profiles", .jobs = 2, .only = -1};
  int c;
  while ((c = getopt_long(argc, argv, "h", longs, NULL)) != -1) {
    char *end = NULL;
    switch (c) {
    case 'o':
      opt->out_dir = optarg;
      break;
    case 'j':
      opt->jobs = (int)strtol(optarg, &end, 10);
      if (*optarg == '\0' || *end != '\0' || opt->jobs < 1 || opt->jobs > 64) {
        fprintf(stderr, ME ": --jobs wants 1..64, got '%s'\n", optarg);
        return 2;
      }
      break;
    case 'r':
      opt->rows = strtol(optarg, &end, 10);
      if (*optarg == '\0' || *end != '\0' || opt->rows < 2 || opt->rows > 1000000) {
        fprintf(stderr, ME ": --rows wants 2..1000000, got '%s'\n", optarg);
        return 2;
      }
      break;
    case 'n':
      opt->only = -1;
      for (int t = 0; t < TRAJECTORY_COUNT; t++)
        if (strcmp(optarg, trajectory_names[t]) == 0) opt->only = t;
      if (opt->only < 0) {
        fprintf(stderr, ME ": --only wants lemniscate, line, triangle or rectangle, got '%s'\n",
                optarg);
        return 2;
      }
      break;
    case 's':
      if (opt->n_extra_sets == MAX_EXTRA_SETS || strchr(optarg, '=') == NULL) {
        fprintf(stderr, ME ": --set wants K=V, at most %d times ('%s')\n", MAX_EXTRA_SETS, optarg);
        return 2;
      }
      opt->extra_sets[opt->n_extra_sets++] = optarg;
      break;
    case 'h':
      usage(stdout);
      return 1;
    default:
      usage(stderr);
      return 2;
    }
  }
  if (optind != argc) {
    fprintf(stderr, ME ": unexpected argument '%s'\n", argv[optind]);
    usage(stderr);
    return 2;
  }
  return 0;
}

/* ---- running ------------------------------------------------------------------------------ */

/* Sets up runs[0..n) and their jobs. Returns 0, or -1 (message printed). */
static int prepare_run(const profiles_options *opt, const char *launcher, profiles_run *run,
                       validate_job *job) {
  const char *traj = trajectory_names[run->trajectory];
  snprintf(run->name, sizeof run->name, "%s-%s", traj, profile_names[run->profile]);
  snprintf(run->scenario, sizeof run->scenario, "paper/%s", traj);
  if (validate_runner_run_dir(ME, opt->out_dir, run->name, run->dir, sizeof run->dir, run->log,
                              sizeof run->log) != 0)
    return -1;
  memset(job, 0, sizeof *job);
  int a = 0;
  job->name = run->name;
  job->log_path = run->log;
  job->argv[a++] = launcher;
  job->argv[a++] = run->scenario;
  job->argv[a++] = "--out";
  job->argv[a++] = run->dir;
  job->argv[a++] = "--fused";
  for (int k = 0; k < 2; k++) {
    if (profile_sets[run->profile][k] == NULL) continue;
    job->argv[a++] = "--set";
    job->argv[a++] = profile_sets[run->profile][k];
  }
  if (opt->rows > 0) {
    snprintf(run->rows_set, sizeof run->rows_set, "trajectory.rows=%ld", opt->rows);
    job->argv[a++] = "--set";
    job->argv[a++] = run->rows_set;
  }
  if (run->profile == PROFILE_FIRMWARE)
    for (int k = 0; k < opt->n_extra_sets; k++) {
      job->argv[a++] = "--set";
      job->argv[a++] = opt->extra_sets[k];
    }
  job->argv[a] = NULL;
  return 0;
}

/* ---- one run's rows ----------------------------------------------------------------------- */

typedef struct {
  cfs_export_rows rows;        /* state and set point target, vehicle 0 */
  double *thrust_pwm;          /* the client's thrust command at each row (zero-order hold) */
  double *target_x, *target_z; /* the target with the rows before the first one filled */
} profiles_data;

static void profiles_data_free(profiles_data *d) {
  cfs_export_rows_free(&d->rows);
  free(d->thrust_pwm);
  free(d->target_x);
  free(d->target_z);
  memset(d, 0, sizeof *d);
}

typedef struct {
  int64_t tick;
  uint64_t order; /* place in the log: equal ticks keep the log's order */
  double thrust_pwm;
} thrust_sample;

static int thrust_sample_compare(const void *a, const void *b) {
  const thrust_sample *pa = a, *pb = b;
  if (pa->tick != pb->tick) return pa->tick < pb->tick ? -1 : 1;
  return pa->order < pb->order ? -1 : (pa->order > pb->order ? 1 : 0);
}

/* The Setpoint thrust_pwm of vehicle 0 held at each row's tick (the latest sample stamped at or
 * before it), as cfs_export holds the state; NaN before the first. */
static int load_thrust(const char *log_path, profiles_data *d, char *err, size_t errlen) {
  cfs_log_header h;
  cfs_log_reader *r = cfs_log_reader_open(log_path, &h, err, errlen);
  if (r == NULL) return -1;
  thrust_sample *samples = NULL;
  size_t n_samples = 0, capacity = 0;
  cfs_log_sample s;
  int rc;
  while ((rc = cfs_log_reader_next(r, &s, err, errlen)) == 1) {
    if (s.vehicle != 0 || strcmp(s.topic, "setpoint") != 0) continue;
    const cfs_log_field *f = cfs_log_sample_field(&s, "thrust_pwm");
    if (f == NULL || f->count != 1) {
      snprintf(err, errlen, "%s: setpoint sample (tick %lld) has no thrust_pwm", log_path,
               (long long)s.tick);
      rc = -1;
      break;
    }
    if (n_samples == capacity) {
      capacity = capacity ? 2 * capacity : 4096;
      thrust_sample *grown = realloc(samples, capacity * sizeof *samples);
      if (grown == NULL) {
        snprintf(err, errlen, "%s: out of memory", log_path);
        rc = -1;
        break;
      }
      samples = grown;
    }
    samples[n_samples++] = (thrust_sample){s.tick, cfs_log_reader_samples(r), f->v[0]};
  }
  cfs_log_reader_close(r);
  if (rc < 0) {
    free(samples);
    return -1;
  }
  if (n_samples > 0) qsort(samples, n_samples, sizeof *samples, thrust_sample_compare);
  size_t next = 0;
  for (size_t row = 0; row < d->rows.rows; row++) {
    const int64_t tick = (int64_t)(row + 1) * d->rows.ticks_per_row;
    while (next < n_samples && samples[next].tick <= tick)
      next++;
    d->thrust_pwm[row] = next > 0 ? samples[next - 1].thrust_pwm : NAN;
  }
  free(samples);
  return 0;
}

static int load_run(const profiles_run *run, profiles_data *d, char *err, size_t errlen) {
  memset(d, 0, sizeof *d);
  if (run_compare_load(run->dir, &d->rows, err, errlen) != 0) return -1;
  const size_t n = d->rows.rows;
  d->thrust_pwm = malloc(n * sizeof *d->thrust_pwm);
  d->target_x = malloc(n * sizeof *d->target_x);
  d->target_z = malloc(n * sizeof *d->target_z);
  if (!d->thrust_pwm || !d->target_x || !d->target_z) {
    snprintf(err, errlen, "%s: out of memory", run->dir);
    return -1;
  }
  size_t first = 0;
  while (first < n && !(isfinite(d->rows.target_x[first]) && isfinite(d->rows.target_z[first])))
    first++;
  if (!d->rows.has_target || first == n) {
    snprintf(err, errlen, "%s: the run logged no set point target_pos_m", run->dir);
    return -1;
  }
  for (size_t i = 0; i < n; i++) {
    d->target_x[i] = d->rows.target_x[i < first ? first : i];
    d->target_z[i] = d->rows.target_z[i < first ? first : i];
  }
  char log_path[PATH_MAX];
  if (run_compare_log_path(run->dir, log_path, sizeof log_path) != 0) {
    snprintf(err, errlen, "%s: path too long", run->dir);
    return -1;
  }
  if (load_thrust(log_path, d, err, errlen) != 0) return -1;
  for (size_t i = 0; i < n; i++)
    if (!isfinite(d->thrust_pwm[i])) {
      snprintf(err, errlen, "%s: no thrust command at or before row %zu", run->dir, i + 1);
      return -1;
    }
  return 0;
}

/* ---- statistics --------------------------------------------------------------------------- */

typedef struct {
  const char *comparison; /* "paper2022 - reference", ... */
  const char *quantity;   /* "x", "z", "xz_distance", "pitch", "thrust" */
  const char *unit;
  paper_stats_error error;
} profiles_line;

#define LINES_PER_TRAJECTORY 10

/* Error of x, z and the x-z distance of one run against its own set points. */
static int reference_lines(const profiles_data *d, const char *comparison, profiles_line *out,
                           double *scratch) {
  const size_t n = d->rows.rows;
  for (size_t i = 0; i < n; i++)
    scratch[i] = hypot(d->rows.x[i] - d->target_x[i], d->rows.z[i] - d->target_z[i]);
  double *zeros = scratch + n;
  memset(zeros, 0, n * sizeof *zeros);
  out[0] = (profiles_line){comparison, "x", "m", {0, 0, 0}};
  out[1] = (profiles_line){comparison, "z", "m", {0, 0, 0}};
  out[2] = (profiles_line){comparison, "xz_distance", "m", {0, 0, 0}};
  if (paper_stats_error_compute(d->rows.x, d->target_x, n, &out[0].error) != 0 ||
      paper_stats_error_compute(d->rows.z, d->target_z, n, &out[1].error) != 0 ||
      paper_stats_error_compute(scratch, zeros, n, &out[2].error) != 0)
    return -1;
  return 0;
}

/* LINES_PER_TRAJECTORY lines; -1 for empty runs or runs of different lengths (err says). */
static int trajectory_lines(const profiles_data d[PROFILE_COUNT], profiles_line *out, char *err,
                            size_t errlen) {
  const size_t n = d[PROFILE_PAPER].rows.rows;
  if (n == 0 || d[PROFILE_FIRMWARE].rows.rows != n) {
    snprintf(err, errlen, "the runs have %zu and %zu rows", n, d[PROFILE_FIRMWARE].rows.rows);
    return -1;
  }
  /* the comparison means something only if both flew the same commanded path */
  for (size_t i = 0; i < n; i++)
    if (fabs(d[PROFILE_FIRMWARE].target_x[i] - d[PROFILE_PAPER].target_x[i]) > 1e-9 ||
        fabs(d[PROFILE_FIRMWARE].target_z[i] - d[PROFILE_PAPER].target_z[i]) > 1e-9) {
      snprintf(err, errlen,
               "the profiles flew different set points: row %zu (%.3f s): cf2firmware (%g, %g), "
               "paper2022 (%g, %g) m",
               i + 1, d[PROFILE_PAPER].rows.time_s[i], d[PROFILE_FIRMWARE].target_x[i],
               d[PROFILE_FIRMWARE].target_z[i], d[PROFILE_PAPER].target_x[i],
               d[PROFILE_PAPER].target_z[i]);
      return -1;
    }
  /* rows are at m / 240 s in both runs whatever their base rates, so row m of one is compared
   * with row m of the other */
  double *scratch = malloc(2 * n * sizeof *scratch);
  if (scratch == NULL) {
    snprintf(err, errlen, "out of memory");
    return -1;
  }
  const profiles_data *a = &d[PROFILE_FIRMWARE], *b = &d[PROFILE_PAPER];
  const char *between = "cf2firmware - paper2022";
  out[6] = (profiles_line){between, "x", "m", {0, 0, 0}};
  out[7] = (profiles_line){between, "z", "m", {0, 0, 0}};
  out[8] = (profiles_line){between, "pitch", "deg", {0, 0, 0}};
  out[9] = (profiles_line){between, "thrust", "pwm", {0, 0, 0}};
  int rc = reference_lines(b, "paper2022 - reference", out, scratch) != 0 ||
                   reference_lines(a, "cf2firmware - reference", out + 3, scratch) != 0 ||
                   paper_stats_error_compute(a->rows.x, b->rows.x, n, &out[6].error) != 0 ||
                   paper_stats_error_compute(a->rows.z, b->rows.z, n, &out[7].error) != 0 ||
                   paper_stats_error_compute(a->rows.pitch_deg, b->rows.pitch_deg, n,
                                             &out[8].error) != 0 ||
                   paper_stats_error_compute(a->thrust_pwm, b->thrust_pwm, n, &out[9].error) != 0
               ? -1
               : 0;
  free(scratch);
  if (rc != 0) snprintf(err, errlen, "statistics failed");
  return rc;
}

/* ---- outputs ------------------------------------------------------------------------------ */

static int write_rows_csv(const char *path, const profiles_data d[PROFILE_COUNT]) {
  FILE *f = validate_runner_create(ME, path);
  if (f == NULL) return -1;
  fprintf(f, "time_s,target_x,target_z");
  for (int p = 0; p < PROFILE_COUNT; p++)
    fprintf(f, ",%s_x,%s_z,%s_pitch_deg,%s_thrust_pwm", profile_names[p], profile_names[p],
            profile_names[p], profile_names[p]);
  fputc('\n', f);
  for (size_t i = 0; i < d[0].rows.rows; i++) {
    fprintf(f, "%.17g,%.17g,%.17g", d[0].rows.time_s[i], d[0].target_x[i], d[0].target_z[i]);
    for (int p = 0; p < PROFILE_COUNT; p++)
      fprintf(f, ",%.17g,%.17g,%.17g,%.17g", d[p].rows.x[i], d[p].rows.z[i], d[p].rows.pitch_deg[i],
              d[p].thrust_pwm[i]);
    fputc('\n', f);
  }
  return validate_runner_close(ME, f, path);
}

static int plot_trajectory(int t, const char *base, const profiles_data d[PROFILE_COUNT]) {
  const profiles_data *paper = &d[PROFILE_PAPER], *fw = &d[PROFILE_FIRMWARE];
  const paper_plot_series series = {
      .n_rows = paper->rows.rows,
      .time_s = paper->rows.time_s,
      .wb_x_m = paper->rows.x,
      .wb_z_m = paper->rows.z,
      .wb_pitch_deg = paper->rows.pitch_deg,
      .ode_x_m = fw->rows.x,
      .ode_z_m = fw->rows.z,
      .ode_pitch_deg = fw->rows.pitch_deg,
      .setpoint_x_m = paper->target_x,
      .setpoint_z_m = paper->target_z,
  };
  char title[96];
  snprintf(title, sizeof title, "%s: paper-2022 vs cf2-firmware (the paper's position client)",
           trajectory_names[t]);
  paper_plot_style style;
  paper_plot_style_default(&style);
  style.title = title;
  style.label_wb = "paper-2022 profile";
  style.label_ode = "cf2-firmware profile";
  style.panel_b = PAPER_PLOT_PANEL_ERROR;
  /* small committed PNGs: half the default size, a bar every 0.25 s */
  style.width_px = 1200;
  style.height_px = 570;
  style.bar_every_rows = 60;
  style.bar_length_px = 20.0;
  char err[512];
  int rc = paper_plot_write(&series, &style, base, err, sizeof err);
  if (rc != 0) fprintf(stderr, ME ": plot %s: %s\n", base, err);
  return rc;
}

static void print_header(void) {
  printf("%-11s %-24s %-12s %-4s %11s %11s %11s\n", "trajectory", "comparison", "quantity", "unit",
         "max", "mean|d|", "std|d|");
}

static void print_line(const char *traj, const profiles_line *l) {
  printf("%-11s %-24s %-12s %-4s %11.4g %11.4g %11.4g\n", traj, l->comparison, l->quantity, l->unit,
         l->error.max_signed, l->error.mean_abs, l->error.std_abs);
}

static void csv_line(FILE *f, const char *traj, const profiles_line *l) {
  fprintf(f, "%s,%s,%s,%s,%.17g,%.17g,%.17g\n", traj, l->comparison, l->quantity, l->unit,
          l->error.max_signed, l->error.mean_abs, l->error.std_abs);
}

int main(int argc, char **argv) {
  /* -h, --help and --version, the same in every cfsim program */
  int standard = cfs_version_standard_options(argc, argv, "cfsim-compare-profiles", usage);
  if (standard >= 0) return standard;
  profiles_options opt;
  int prc = parse_options(argc, argv, &opt);
  if (prc != 0) return prc == 1 ? 0 : prc;

  char launcher[PATH_MAX];
  if (validate_runner_sibling("cfsim-launch", launcher, sizeof launcher) != 0) {
    fprintf(stderr, ME ": cfsim-launch not found beside this program\n");
    return 1;
  }
  if (validate_runner_mkdirs(opt.out_dir) != 0) {
    fprintf(stderr, ME ": cannot create %s: %s\n", opt.out_dir, strerror(errno));
    return 1;
  }

  profiles_run runs[TRAJECTORY_COUNT * PROFILE_COUNT];
  validate_job jobs[TRAJECTORY_COUNT * PROFILE_COUNT];
  int n_runs = 0;
  for (int t = 0; t < TRAJECTORY_COUNT; t++) {
    if (opt.only >= 0 && t != opt.only) continue;
    for (int p = 0; p < PROFILE_COUNT; p++) {
      runs[n_runs] = (profiles_run){.trajectory = t, .profile = p};
      if (prepare_run(&opt, launcher, &runs[n_runs], &jobs[n_runs]) != 0) return 1;
      n_runs++;
    }
  }
  fprintf(stderr, ME ": %d runs (--fused), %d at a time, into %s/runs\n", n_runs, opt.jobs,
          opt.out_dir);
  int signal_number = 0;
  if (validate_runner_run(jobs, (size_t)n_runs, opt.jobs, validate_runner_report, ME,
                          &signal_number) != 0) {
    fprintf(stderr, ME ": interrupted by signal %d\n", signal_number);
    return 128 + signal_number;
  }

  char csv_path[PATH_MAX];
  if (snprintf(csv_path, sizeof csv_path, "%s/profiles.csv", opt.out_dir) >= (int)sizeof csv_path) {
    fprintf(stderr, ME ": output path too long: %s\n", opt.out_dir);
    return 1;
  }
  FILE *csv = validate_runner_create(ME, csv_path);
  if (csv == NULL) return 1;
  fprintf(csv, "trajectory,comparison,quantity,unit,max_signed,mean_abs,std_abs\n");
  print_header();
  int status = 0;
  for (int r = 0; r < n_runs; r += PROFILE_COUNT) {
    const char *traj = trajectory_names[runs[r].trajectory];
    profiles_data d[PROFILE_COUNT];
    memset(d, 0, sizeof d);
    char err[2048];
    int ok = 1;
    for (int p = 0; p < PROFILE_COUNT && ok; p++) {
      if (jobs[r + p].state != VALIDATE_JOB_OK) {
        fprintf(stderr, ME ": %s: run %s failed (see %s)\n", traj, runs[r + p].name,
                runs[r + p].log);
        ok = 0;
      } else if (load_run(&runs[r + p], &d[p], err, sizeof err) != 0) {
        fprintf(stderr, ME ": %s: %s\n", traj, err);
        ok = 0;
      }
    }
    profiles_line lines[LINES_PER_TRAJECTORY];
    if (ok && trajectory_lines(d, lines, err, sizeof err) != 0) {
      fprintf(stderr, ME ": %s: %s\n", traj, err);
      ok = 0;
    }
    if (ok) {
      for (int k = 0; k < LINES_PER_TRAJECTORY; k++) {
        print_line(traj, &lines[k]);
        csv_line(csv, traj, &lines[k]);
      }
      char path[PATH_MAX];
      snprintf(path, sizeof path, "%s/%s.csv", opt.out_dir, traj);
      if (write_rows_csv(path, d) != 0) ok = 0;
      snprintf(path, sizeof path, "%s/%s", opt.out_dir, traj);
      if (plot_trajectory(runs[r].trajectory, path, d) != 0) ok = 0;
    }
    if (!ok) status = 1;
    for (int p = 0; p < PROFILE_COUNT; p++)
      profiles_data_free(&d[p]);
  }
  if (validate_runner_close(ME, csv, csv_path) != 0) status = 1;
  paper_plot_release_static_data();
  if (fflush(stdout) != 0) {
    fprintf(stderr, ME ": cannot write the output\n");
    status = 1;
  }
  return status;
}
