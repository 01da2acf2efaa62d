/* run_compare: the paper's error statistics between two cfsim runs (docs/model/paper-2022.md
 * section 8), used by cfsim-compare and cfsim-validate.
 *
 * A run is a run directory or its run.cbor. Both runs are read as rows of vehicle 0 at 240 Hz
 * (cfs_export.h) and compared one to one, row m of A with row m of B, with no resampling: so
 * the two must have the same row count and base rate, and each log must be whole. */
#ifndef RUN_COMPARE_H
#define RUN_COMPARE_H

#include <stddef.h>

#include "cfs_export.h"
#include "paper_stats.h"

typedef struct {
  size_t rows;
  paper_stats_error error[PAPER_STATS_NQUANTITY]; /* of d = A - B for x (m), z (m), pitch (deg) */
  double max_abs_pitch_deg[2];                    /* max |pitch| of run A and of run B */
} run_compare_result;

/* The log of a run: "DIR/run.cbor" when run is a directory, else run itself. Returns 0, or -1
 * when the path does not fit in size. */
int run_compare_log_path(const char *run, char *path, size_t size);

/* Loads the rows of vehicle 0. Fails (-1, err names the file) for a log that cannot be read,
 * a truncated or damaged log (no valid trailer), and a run whose trailer says it was aborted:
 * statistics over part of a run would be meaningless. Returns 0 with rows to free with
 * cfs_export_rows_free. */
int run_compare_load(const char *run, cfs_export_rows *rows, char *err, size_t err_size);

/* Row m of a column of the table's quantity: x, z or pitch_deg. */
const double *run_compare_column(const cfs_export_rows *rows, paper_stats_quantity q);

/* Statistics of A - B. Returns 0, or -1 when the row counts or the base rates differ (err names
 * both, with name_a and name_b). */
int run_compare_rows(const cfs_export_rows *a, const char *name_a, const cfs_export_rows *b,
                     const char *name_b, run_compare_result *out, char *err, size_t err_size);

#endif
