#include "paper_stats.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- statistics -------------------------------------------------------------------------- */

int paper_stats_error_compute(const double *a, const double *b, size_t n, paper_stats_error *out) {
  if (a == NULL || b == NULL || out == NULL || n == 0) return -1;
  double max_signed = a[0] - b[0];
  double sum_abs = 0.0;
  for (size_t i = 0; i < n; i++) {
    const double d = a[i] - b[i];
    if (d > max_signed) max_signed = d;
    sum_abs += fabs(d);
  }
  const double mean_abs = sum_abs / (double)n;
  /* two passes: the variance of |d| around its mean, without cancellation */
  double sum_sq = 0.0;
  for (size_t i = 0; i < n; i++) {
    const double dev = fabs(a[i] - b[i]) - mean_abs;
    sum_sq += dev * dev;
  }
  out->max_signed = max_signed;
  out->mean_abs = mean_abs;
  out->std_abs = sqrt(sum_sq / (double)n);
  return 0;
}

double paper_stats_max_abs(const double *a, size_t n) {
  if (a == NULL || n == 0) return NAN;
  double max_abs = fabs(a[0]);
  for (size_t i = 1; i < n; i++) {
    if (fabs(a[i]) > max_abs) max_abs = fabs(a[i]);
  }
  return max_abs;
}

int paper_stats_format(double value, int significant, char *buf, size_t size) {
  if (buf == NULL || size == 0 || significant < 1 || significant > 17) return -1;
  int len;
  if (!isfinite(value)) {
    len = snprintf(buf, size, "%s", isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf"));
  } else if (value == 0.0) {
    len = snprintf(buf, size, "%.*f", significant - 1, 0.0);
  } else {
    /* printf's own rounding decides the decimal exponent (0.09996 -> 1.00e-01) */
    char sci[40];
    if (snprintf(sci, sizeof sci, "%.*e", significant - 1, value) >= (int)sizeof sci) return -1;
    const char *e = strchr(sci, 'e');
    if (e == NULL) return -1;
    const int exponent = atoi(e + 1);
    const int decimals = significant - 1 - exponent;
    if (decimals >= 0) {
      len = snprintf(buf, size, "%.*f", decimals, value);
    } else {
      len = snprintf(buf, size, "%.0f", strtod(sci, NULL)); /* 123456 -> 123000 */
    }
  }
  return (len < 0 || (size_t)len >= size) ? -1 : 0;
}

int paper_stats_format_paper(double value, char *buf, size_t size) {
  return paper_stats_format(value, 3, buf, size);
}

const char *paper_stats_quantity_name(paper_stats_quantity q) {
  switch (q) {
  case PAPER_STATS_Q_X:
    return "x";
  case PAPER_STATS_Q_Z:
    return "z";
  case PAPER_STATS_Q_PITCH:
    return "pitch";
  case PAPER_STATS_NQUANTITY:
    break;
  }
  return "?";
}

const char *paper_stats_quantity_unit(paper_stats_quantity q) {
  return q == PAPER_STATS_Q_PITCH ? "deg" : (q < PAPER_STATS_NQUANTITY ? "m" : "?");
}

int paper_stats_run_table(const paper_stats_run *run, paper_stats_table *table) {
  if (run == NULL || table == NULL || run->n_rows == 0) return -1;
  static const paper_stats_channel channel_of[PAPER_STATS_NQUANTITY] = {
      PAPER_STATS_X, PAPER_STATS_Z, PAPER_STATS_PITCH};
  for (int q = 0; q < PAPER_STATS_NQUANTITY; q++) {
    const paper_stats_channel c = channel_of[q];
    if (paper_stats_error_compute(run->wb[c], run->ode[c], run->n_rows, &table->error[q]) != 0)
      return -1;
  }
  table->ode_max_abs_pitch_deg = paper_stats_max_abs(run->ode[PAPER_STATS_PITCH], run->n_rows);
  return 0;
}

/* ---- CSV helpers ------------------------------------------------------------------------- */

static void set_err(char *err, size_t err_size, const char *fmt, ...) {
  if (err == NULL || err_size == 0) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err, err_size, fmt, ap);
  va_end(ap);
}

static void strip_eol(char *line) {
  size_t n = strlen(line);
  while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r'))
    line[--n] = '\0';
}

/* Splits line in place at commas; returns the field count (at most max_fields + 1, so that
 * an extra field is detectable). */
static size_t split_fields(char *line, char **fields, size_t max_fields) {
  size_t n = 0;
  char *p = line;
  for (;;) {
    if (n <= max_fields) {
      if (n < max_fields) fields[n] = p;
      n++;
    }
    char *comma = strchr(p, ',');
    if (comma == NULL) break;
    *comma = '\0';
    p = comma + 1;
  }
  return n;
}

/* Whole field as a number; an empty field is rejected unless allow_empty (then NaN). */
static int parse_number(const char *field, int allow_empty, double *out) {
  while (*field == ' ')
    field++;
  if (*field == '\0') {
    if (!allow_empty) return -1;
    *out = NAN;
    return 0;
  }
  char *end;
  errno = 0;
  const double v = strtod(field, &end);
  while (*end == ' ')
    end++;
  if (*end != '\0' || (errno == ERANGE && fabs(v) == HUGE_VAL)) return -1;
  *out = v;
  return 0;
}

/* ---- run CSVs ---------------------------------------------------------------------------- */

#define RUN_FIELDS_REFERENCE 13 /* time + 6 wb + 6 ode */
#define RUN_FIELDS_SEED 14      /* (time + 6) per run */

static const char *const reference_header =
    "time_s,wb_x,wb_y,wb_z,wb_roll_deg,wb_pitch_deg,wb_yaw_deg,"
    "ode_x,ode_y,ode_z,ode_roll_deg,ode_pitch_deg,ode_yaw_deg";

void paper_stats_run_free(paper_stats_run *run) {
  if (run == NULL) return;
  free(run->time_s);
  for (int c = 0; c < PAPER_STATS_NCHANNEL; c++) {
    free(run->wb[c]);
    free(run->ode[c]);
  }
  memset(run, 0, sizeof *run);
}

static int run_reserve(paper_stats_run *run, size_t capacity) {
  double **columns[1 + 2 * PAPER_STATS_NCHANNEL];
  columns[0] = &run->time_s;
  for (int c = 0; c < PAPER_STATS_NCHANNEL; c++) {
    columns[1 + c] = &run->wb[c];
    columns[1 + PAPER_STATS_NCHANNEL + c] = &run->ode[c];
  }
  for (size_t k = 0; k < sizeof columns / sizeof columns[0]; k++) {
    double *grown = realloc(*columns[k], capacity * sizeof(double));
    if (grown == NULL) return -1;
    *columns[k] = grown;
  }
  return 0;
}

int paper_stats_run_load(const char *path, paper_stats_run *run, char *err, size_t err_size) {
  if (run == NULL || path == NULL) return -1;
  memset(run, 0, sizeof *run);
  FILE *f = fopen(path, "r");
  if (f == NULL) {
    set_err(err, err_size, "%s: %s", path, strerror(errno));
    return -1;
  }
  char *line = NULL;
  size_t line_cap = 0;
  size_t capacity = 0;
  size_t line_no = 0;
  int n_fields = 0;
  int status = -1;

  /* header: the reference layout has one line, the seed log two */
  if (getline(&line, &line_cap, f) < 0) {
    set_err(err, err_size, "%s: empty file", path);
    goto done;
  }
  line_no++;
  strip_eol(line);
  if (strcmp(line, reference_header) == 0) {
    n_fields = RUN_FIELDS_REFERENCE;
  } else if (strcmp(line, "1,1,1,1,1,1,1,2,2,2,2,2,2,2") == 0) {
    n_fields = RUN_FIELDS_SEED;
    if (getline(&line, &line_cap, f) < 0 || strncmp(line, "Time,Pos x,", 11) != 0) {
      set_err(err, err_size, "%s:2: expected the seed log's column names", path);
      goto done;
    }
    line_no++;
  } else {
    set_err(err, err_size, "%s:1: unknown header (neither reference nor seed-log layout)", path);
    goto done;
  }

  while (getline(&line, &line_cap, f) >= 0) {
    line_no++;
    strip_eol(line);
    if (line[0] == '\0') continue;
    char *fields[RUN_FIELDS_SEED];
    double v[RUN_FIELDS_SEED];
    if (split_fields(line, fields, (size_t)n_fields) != (size_t)n_fields) {
      set_err(err, err_size, "%s:%zu: expected %d fields", path, line_no, n_fields);
      goto done;
    }
    for (int k = 0; k < n_fields; k++) {
      if (parse_number(fields[k], 0, &v[k]) != 0) {
        set_err(err, err_size, "%s:%zu: field %d is not a number", path, line_no, k + 1);
        goto done;
      }
    }
    if (run->n_rows == capacity) {
      capacity = capacity ? 2 * capacity : 1024;
      if (run_reserve(run, capacity) != 0) {
        set_err(err, err_size, "%s: out of memory", path);
        goto done;
      }
    }
    const size_t r = run->n_rows++;
    run->time_s[r] = v[0];
    /* reference: time, 6 wb, 6 ode; seed: time, 6 run 1, time, 6 run 2 */
    const int ode_first = (n_fields == RUN_FIELDS_SEED) ? 8 : 7;
    for (int c = 0; c < PAPER_STATS_NCHANNEL; c++) {
      run->wb[c][r] = v[1 + c];
      run->ode[c][r] = v[ode_first + c];
    }
  }
  if (ferror(f)) {
    set_err(err, err_size, "%s: read error", path);
    goto done;
  }
  if (run->n_rows == 0) {
    set_err(err, err_size, "%s: no data rows", path);
    goto done;
  }
  status = 0;
done:
  free(line);
  fclose(f);
  if (status != 0) paper_stats_run_free(run);
  return status;
}

/* ---- paper-tables.csv -------------------------------------------------------------------- */

#define TABLE_FIELDS 11

static int copy_field(char *dst, size_t dst_size, const char *src) {
  const size_t n = strlen(src);
  if (n == 0 || n >= dst_size) return -1;
  memcpy(dst, src, n + 1);
  return 0;
}

static int quantity_from_name(const char *name, paper_stats_quantity *q) {
  for (int k = 0; k < PAPER_STATS_NQUANTITY; k++) {
    if (strcmp(name, paper_stats_quantity_name((paper_stats_quantity)k)) == 0) {
      *q = (paper_stats_quantity)k;
      return 0;
    }
  }
  return -1;
}

static int parse_table_row(char **fld, paper_stats_table_row *row) {
  double rows, start_x, start_z;
  if (copy_field(row->table, sizeof row->table, fld[0]) != 0 ||
      copy_field(row->trajectory, sizeof row->trajectory, fld[1]) != 0 ||
      parse_number(fld[2], 0, &rows) != 0 || parse_number(fld[3], 0, &start_x) != 0 ||
      parse_number(fld[4], 0, &start_z) != 0 || quantity_from_name(fld[5], &row->quantity) != 0 ||
      copy_field(row->unit, sizeof row->unit, fld[6]) != 0 ||
      parse_number(fld[7], 0, &row->error.max_signed) != 0 ||
      parse_number(fld[8], 0, &row->error.mean_abs) != 0 ||
      parse_number(fld[9], 0, &row->error.std_abs) != 0 ||
      parse_number(fld[10], 1, &row->ode_max_abs_pitch_deg) != 0)
    return -1;
  if (rows < 1 || rows != floor(rows)) return -1;
  row->rows = (long)rows;
  row->start_x_m = start_x;
  row->start_z_m = start_z;
  return 0;
}

int paper_stats_tables_load(const char *path, paper_stats_table_row *rows, size_t capacity,
                            size_t *n_rows, char *err, size_t err_size) {
  if (path == NULL || rows == NULL || n_rows == NULL) return -1;
  *n_rows = 0;
  FILE *f = fopen(path, "r");
  if (f == NULL) {
    set_err(err, err_size, "%s: %s", path, strerror(errno));
    return -1;
  }
  char *line = NULL;
  size_t line_cap = 0;
  size_t line_no = 0;
  int status = -1;
  while (getline(&line, &line_cap, f) >= 0) {
    line_no++;
    strip_eol(line);
    if (line_no == 1) {
      if (strncmp(line, "table,trajectory,rows,", 22) != 0) {
        set_err(err, err_size, "%s:1: not a paper-tables header", path);
        goto done;
      }
      continue;
    }
    if (line[0] == '\0') continue;
    if (*n_rows == capacity) {
      set_err(err, err_size, "%s: more than %zu rows", path, capacity);
      goto done;
    }
    char *fields[TABLE_FIELDS];
    if (split_fields(line, fields, TABLE_FIELDS) != TABLE_FIELDS ||
        parse_table_row(fields, &rows[*n_rows]) != 0) {
      set_err(err, err_size, "%s:%zu: malformed row", path, line_no);
      goto done;
    }
    (*n_rows)++;
  }
  if (ferror(f)) {
    set_err(err, err_size, "%s: read error", path);
    goto done;
  }
  status = 0;
done:
  free(line);
  fclose(f);
  return status;
}

const paper_stats_table_row *paper_stats_tables_find(const paper_stats_table_row *rows,
                                                     size_t n_rows, const char *table,
                                                     paper_stats_quantity quantity) {
  for (size_t i = 0; i < n_rows; i++) {
    if (strcmp(rows[i].table, table) == 0 && rows[i].quantity == quantity) return &rows[i];
  }
  return NULL;
}
