/* paper_stats: the paper's error statistics between two runs (docs/model/paper-2022.md section 8),
 * the paper's number format, and loaders for the reference CSVs in data/reference/.
 *
 * The statistics are pure functions over arrays. The loaders read files and allocate; they live
 * in the same module because every tool that computes a table also needs them. */
#ifndef PAPER_STATS_H
#define PAPER_STATS_H

#include <stddef.h>

/* Error statistics of d = a - b over all rows, as the paper's tables print them. */
typedef struct {
  double max_signed; /* max(d): the signed maximum, not max |d| (paper "Max error") */
  double mean_abs;   /* mean |d| */
  double std_abs;    /* population standard deviation (ddof 0) of |d| */
} paper_stats_error;

/* Returns 0, or -1 when n == 0 or a pointer is NULL (out is then untouched). */
int paper_stats_error_compute(const double *a, const double *b, size_t n, paper_stats_error *out);

/* max |a[i]|; NaN when n == 0. */
double paper_stats_max_abs(const double *a, size_t n);

/* value with `significant` significant digits, keeping trailing zeros: 0.08 -> "0.0800",
 * 24.72 -> "24.7", 123456 -> "123000" (never exponent notation). Returns 0, or -1 when
 * significant < 1 or buf is too small. */
int paper_stats_format(double value, int significant, char *buf, size_t size);

/* The digits the paper prints in Tables III-VII: 3 significant digits. */
int paper_stats_format_paper(double value, char *buf, size_t size);

/* Logged channels, in the CSV column order. */
typedef enum {
  PAPER_STATS_X,     /* m */
  PAPER_STATS_Y,     /* m */
  PAPER_STATS_Z,     /* m */
  PAPER_STATS_ROLL,  /* deg */
  PAPER_STATS_PITCH, /* deg, Crazyflie sign (positive = nose up) */
  PAPER_STATS_YAW,   /* deg */
  PAPER_STATS_NCHANNEL
} paper_stats_channel;

/* A white-box run and an ODE run logged row by row at the same 240 Hz times. */
typedef struct {
  size_t n_rows;
  double *time_s;
  double *wb[PAPER_STATS_NCHANNEL];  /* run 1: the white-box model */
  double *ode[PAPER_STATS_NCHANNEL]; /* run 2: the ODE model */
} paper_stats_run;

/* Loads either layout:
 *  - reference-line-paper2022.csv: header "time_s,wb_x,...,wb_yaw_deg,ode_x,...,ode_yaw_deg";
 *  - the seed's log.csv (seed-log-*.csv): a row of run ids, a row of names, then per row
 *    time,x,y,z,roll,pitch,yaw of run 1 followed by the same of run 2 (run 1 -> wb, 2 -> ode).
 * Returns 0, or -1 with a one-line reason in err (may be NULL) and run zeroed. Free with
 * paper_stats_run_free. */
int paper_stats_run_load(const char *path, paper_stats_run *run, char *err, size_t err_size);
void paper_stats_run_free(paper_stats_run *run);

/* The quantities of the paper's tables. */
typedef enum {
  PAPER_STATS_Q_X,     /* m */
  PAPER_STATS_Q_Z,     /* m */
  PAPER_STATS_Q_PITCH, /* deg */
  PAPER_STATS_NQUANTITY
} paper_stats_quantity;

const char *paper_stats_quantity_name(paper_stats_quantity q); /* "x", "z", "pitch" */
const char *paper_stats_quantity_unit(paper_stats_quantity q); /* "m", "m", "deg" */

/* One paper table: WB - ODE errors of x, z, pitch and the largest |ODE pitch|. */
typedef struct {
  paper_stats_error error[PAPER_STATS_NQUANTITY];
  double ode_max_abs_pitch_deg;
} paper_stats_table;

/* Returns 0, or -1 for an empty run. */
int paper_stats_run_table(const paper_stats_run *run, paper_stats_table *table);

/* One row of paper-tables.csv. */
typedef struct {
  char table[8];       /* "III" .. "VII" */
  char trajectory[32]; /* "lemniscate", "line", ... */
  long rows;           /* CSV rows of the run */
  double start_x_m, start_z_m;
  paper_stats_quantity quantity;
  char unit[8];
  paper_stats_error error;
  double ode_max_abs_pitch_deg; /* NaN where the paper gives none (Table VII) */
} paper_stats_table_row;

/* Loads up to `capacity` rows of paper-tables.csv; *n_rows gets the count. Returns 0, or -1
 * with a reason in err (a malformed line, an unknown quantity, more rows than capacity). */
int paper_stats_tables_load(const char *path, paper_stats_table_row *rows, size_t capacity,
                            size_t *n_rows, char *err, size_t err_size);

/* The row of `table` ("IV") and `quantity`, or NULL. */
const paper_stats_table_row *paper_stats_tables_find(const paper_stats_table_row *rows,
                                                     size_t n_rows, const char *table,
                                                     paper_stats_quantity quantity);

#endif
