/* cfsim-compare: `./cfsim compare RUN_A RUN_B [--csv]`, the paper's error table between two runs.
 *
 * RUN is a run directory or its run.cbor. For x, z and pitch over all 240 Hz rows of vehicle 0:
 * the maximum of the signed difference A - B, and the mean and population std of |A - B|, as the
 * paper's Tables III-VII print them; then max |pitch| of each run. With --csv, stdout gets only
 * "quantity,max_signed,mean_abs,std_abs" lines (full precision) instead of the table. */
#include <stdio.h>
#include <string.h>

#include "run_compare.h"
#include "cfs_version.h"

static void usage(FILE *out) {
  fprintf(out,
          "usage: %s RUN_A RUN_B [--csv]\n"
          "  RUN is a run directory or its run.cbor; statistics are of A - B.\n"
          "  --csv  print quantity,max_signed,mean_abs,std_abs lines instead of the table\n"
          "  the profiles comparison: cfsim-compare-profiles --help\n",
          cfs_version_command("cfsim-compare"));
}

static void print_table(const char *name_a, const char *name_b, const run_compare_result *r,
                        const cfs_export_rows *a) {
  printf("A: %s\nB: %s\n", name_a, name_b);
  printf("%zu rows (%.4f s at %d Hz, base rate %u Hz)\n\n", r->rows, a->time_s[r->rows - 1],
         CFS_EXPORT_ROW_HZ, a->base_rate_hz);
  printf("%-12s %14s %14s %14s\n", "quantity", "max(A - B)", "mean |A - B|", "std |A - B|");
  for (int q = 0; q < PAPER_STATS_NQUANTITY; q++) {
    char label[32];
    snprintf(label, sizeof label, "%s [%s]", paper_stats_quantity_name(q),
             paper_stats_quantity_unit(q));
    printf("%-12s %14.6g %14.6g %14.6g\n", label, r->error[q].max_signed, r->error[q].mean_abs,
           r->error[q].std_abs);
  }
  printf("\nmax |pitch|: A %.2f deg, B %.2f deg\n", r->max_abs_pitch_deg[0],
         r->max_abs_pitch_deg[1]);
}

int main(int argc, char **argv) {
  /* -h, --help and --version, the same in every cfsim program */
  int standard = cfs_version_standard_options(argc, argv, "cfsim-compare", usage);
  if (standard >= 0) return standard;
  const char *runs[2] = {NULL, NULL};
  int n_runs = 0, csv = 0;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--csv") == 0) {
      csv = 1;
    } else if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
      usage(stdout);
      return 0;
    } else if (argv[i][0] == '-' || n_runs == 2) {
      usage(stderr);
      return 2;
    } else {
      runs[n_runs++] = argv[i];
    }
  }
  if (n_runs != 2) {
    usage(stderr);
    return 2;
  }

  char err[2048];
  cfs_export_rows rows[2];
  for (int k = 0; k < 2; k++) {
    if (run_compare_load(runs[k], &rows[k], err, sizeof err) != 0) {
      fprintf(stderr, "cfsim compare: %s\n", err);
      if (k == 1) cfs_export_rows_free(&rows[0]);
      return 1;
    }
  }
  run_compare_result result;
  int status = 0;
  if (run_compare_rows(&rows[0], runs[0], &rows[1], runs[1], &result, err, sizeof err) != 0) {
    fprintf(stderr, "cfsim compare: %s\n", err);
    status = 1;
  } else if (csv) {
    printf("quantity,max_signed,mean_abs,std_abs\n");
    for (int q = 0; q < PAPER_STATS_NQUANTITY; q++)
      printf("%s,%.17g,%.17g,%.17g\n", paper_stats_quantity_name(q), result.error[q].max_signed,
             result.error[q].mean_abs, result.error[q].std_abs);
  } else {
    print_table(runs[0], runs[1], &result, &rows[0]);
  }
  cfs_export_rows_free(&rows[0]);
  cfs_export_rows_free(&rows[1]);
  if (status == 0 && fflush(stdout) != 0) {
    fprintf(stderr, "cfsim compare: cannot write the output\n");
    status = 1;
  }
  return status;
}
