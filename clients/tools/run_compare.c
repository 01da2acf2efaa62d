#include "run_compare.h"

#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "cfs_log.h"

int run_compare_log_path(const char *run, char *path, size_t size) {
  struct stat st;
  int n;
  if (stat(run, &st) == 0 && S_ISDIR(st.st_mode))
    n = snprintf(path, size, "%s/run.cbor", run);
  else
    n = snprintf(path, size, "%s", run);
  return n >= 0 && (size_t)n < size ? 0 : -1;
}

/* The trailer's exit text of a whole log ("completed" or "aborted: ..."). The export already
 * checked that the log is whole, so a failure here is a read error. */
static int log_exit_text(const char *log_path, char *exit_text, size_t size, char *err,
                         size_t err_size) {
  cfs_log_header h;
  cfs_log_reader *r = cfs_log_reader_open(log_path, &h, err, err_size);
  if (r == NULL) return -1;
  cfs_log_sample s;
  int rc;
  while ((rc = cfs_log_reader_next(r, &s, err, err_size)) == 1) {
  }
  const cfs_log_trailer *t = rc == 0 ? cfs_log_reader_trailer(r) : NULL;
  if (t != NULL) snprintf(exit_text, size, "%s", t->exit);
  cfs_log_reader_close(r);
  return t != NULL ? 0 : -1;
}

int run_compare_load(const char *run, cfs_export_rows *rows, char *err, size_t err_size) {
  char path[1024], why[1024] = "";
  if (run_compare_log_path(run, path, sizeof path) != 0) {
    snprintf(err, err_size, "%s: path too long", run);
    return -1;
  }
  const int rc = cfs_export_load_rows(path, 0, rows, why, sizeof why);
  if (rc < 0) {
    if (strstr(why, path) != NULL)
      snprintf(err, err_size, "%s", why);
    else
      snprintf(err, err_size, "%s: %s", path, why);
    return -1;
  }
  if (rc > 0) {
    cfs_export_rows_free(rows);
    snprintf(err, err_size,
             "%s: the log is not whole, statistics over part of a run are meaningless (%s)", path,
             why);
    return -1;
  }
  char exit_text[CFS_LOG_EXIT_LEN];
  if (log_exit_text(path, exit_text, sizeof exit_text, why, sizeof why) != 0) {
    cfs_export_rows_free(rows);
    snprintf(err, err_size, "%s", why);
    return -1;
  }
  if (strcmp(exit_text, "completed") != 0) {
    cfs_export_rows_free(rows);
    snprintf(err, err_size, "%s: the run did not complete (%s)", path, exit_text);
    return -1;
  }
  return 0;
}

const double *run_compare_column(const cfs_export_rows *rows, paper_stats_quantity q) {
  switch (q) {
  case PAPER_STATS_Q_X:
    return rows->x;
  case PAPER_STATS_Q_Z:
    return rows->z;
  case PAPER_STATS_Q_PITCH:
    return rows->pitch_deg;
  default:
    return NULL;
  }
}

int run_compare_rows(const cfs_export_rows *a, const char *name_a, const cfs_export_rows *b,
                     const char *name_b, run_compare_result *out, char *err, size_t err_size) {
  if (a->base_rate_hz != b->base_rate_hz) {
    snprintf(err, err_size,
             "the runs have different base rates: %s %u Hz, %s %u Hz (rows are compared one to "
             "one)",
             name_a, a->base_rate_hz, name_b, b->base_rate_hz);
    return -1;
  }
  if (a->rows != b->rows) {
    snprintf(err, err_size,
             "the runs have different row counts: %s %zu rows, %s %zu rows (rows are compared one "
             "to one)",
             name_a, a->rows, name_b, b->rows);
    return -1;
  }
  if (a->rows == 0) {
    snprintf(err, err_size, "the runs have no rows: %s, %s", name_a, name_b);
    return -1;
  }
  out->rows = a->rows;
  for (int q = 0; q < PAPER_STATS_NQUANTITY; q++) {
    if (paper_stats_error_compute(run_compare_column(a, q), run_compare_column(b, q), a->rows,
                                  &out->error[q]) != 0) {
      snprintf(err, err_size, "cannot compute the %s statistics", paper_stats_quantity_name(q));
      return -1;
    }
  }
  out->max_abs_pitch_deg[0] = paper_stats_max_abs(a->pitch_deg, a->rows);
  out->max_abs_pitch_deg[1] = paper_stats_max_abs(b->pitch_deg, b->rows);
  return 0;
}
