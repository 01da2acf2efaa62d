/* Tests of the paper's error statistics and number format (clients/tools/paper_stats.c). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "paper_stats.h"

#define REFERENCE_DIR CFSIM_REFERENCE_DIR

static void assert_near(double actual, double expected, double tol) {
  if (!(fabs(actual - expected) <= tol)) {
    fail_msg("got %.12g, expected %.12g (tolerance %g)", actual, expected, tol);
  }
}

/* d = a - b = {1, -1, 0, 3}: max(d) = 3; |d| = {1, 1, 0, 3}, mean 5/4 = 1.25;
 * variance = ((1-1.25)^2 * 2 + 1.25^2 + 1.75^2) / 4 = (0.125 + 1.5625 + 3.0625) / 4 = 1.1875 */
static void test_error_statistics_by_hand(void **unused) {
  (void)unused;
  const double a[] = {1.0, 2.0, 3.0, 4.0};
  const double b[] = {0.0, 3.0, 3.0, 1.0};
  paper_stats_error e;
  assert_int_equal(paper_stats_error_compute(a, b, 4, &e), 0);
  assert_near(e.max_signed, 3.0, 0);
  assert_near(e.mean_abs, 1.25, 1e-15);
  assert_near(e.std_abs, sqrt(1.1875), 1e-15);
}

/* The paper's max error is signed: with a below b everywhere it is negative, not max |d|. */
static void test_max_error_is_signed(void **unused) {
  (void)unused;
  const double a[] = {0.0, 0.0};
  const double b[] = {1.0, 2.0};
  paper_stats_error e;
  assert_int_equal(paper_stats_error_compute(a, b, 2, &e), 0);
  assert_near(e.max_signed, -1.0, 0);
  assert_near(e.mean_abs, 1.5, 0);
  assert_near(e.std_abs, 0.5, 1e-15);
  assert_near(paper_stats_max_abs(b, 2), 2.0, 0);
  const double c[] = {3.0, -31.93, 12.0};
  assert_near(paper_stats_max_abs(c, 3), 31.93, 0);
}

static void test_rejects_empty_input(void **unused) {
  (void)unused;
  const double a[] = {1.0};
  paper_stats_error e = {7.0, 7.0, 7.0};
  assert_int_equal(paper_stats_error_compute(a, a, 0, &e), -1);
  assert_int_equal(paper_stats_error_compute(NULL, a, 1, &e), -1);
  assert_near(e.max_signed, 7.0, 0);
  assert_true(isnan(paper_stats_max_abs(a, 0)));
}

static void expect_format(double value, const char *expected) {
  char buf[32];
  assert_int_equal(paper_stats_format_paper(value, buf, sizeof buf), 0);
  assert_string_equal(buf, expected);
}

static void test_format_three_significant_digits(void **unused) {
  (void)unused;
  expect_format(0.2431, "0.243");
  expect_format(0.08373, "0.0837");
  expect_format(0.07997, "0.0800"); /* the trailing zeros stay */
  expect_format(9.118, "9.12");
  expect_format(24.72, "24.7");
  expect_format(2.404, "2.40");
  expect_format(0.1301, "0.130");
  expect_format(0.09996, "0.100"); /* rounding moves the decimal exponent */
  expect_format(-0.0123456, "-0.0123");
  expect_format(123456.0, "123000");
  expect_format(0.0, "0.00");
  char small[4];
  assert_int_equal(paper_stats_format_paper(0.0837, small, sizeof small), -1);
  char buf[16];
  assert_int_equal(paper_stats_format(31.934, 4, buf, sizeof buf), 0);
  assert_string_equal(buf, "31.93");
  assert_int_equal(paper_stats_format(1.0, 0, buf, sizeof buf), -1);
}

static void test_tables_load(void **unused) {
  (void)unused;
  paper_stats_table_row rows[32];
  size_t n = 0;
  char err[256];
  if (paper_stats_tables_load(REFERENCE_DIR "/paper-tables.csv", rows, 32, &n, err, sizeof err))
    fail_msg("%s", err);
  assert_int_equal(n, 15);
  const paper_stats_table_row *iv = paper_stats_tables_find(rows, n, "IV", PAPER_STATS_Q_X);
  assert_non_null(iv);
  assert_string_equal(iv->trajectory, "line");
  assert_int_equal(iv->rows, 1701);
  assert_near(iv->start_x_m, 0.0, 0);
  assert_near(iv->start_z_m, 2.0, 0);
  assert_string_equal(iv->unit, "m");
  assert_near(iv->error.max_signed, 0.353, 0);
  assert_near(iv->error.mean_abs, 0.172, 0);
  assert_near(iv->error.std_abs, 0.114, 0);
  assert_near(iv->ode_max_abs_pitch_deg, 31.93, 0);
  const paper_stats_table_row *vii = paper_stats_tables_find(rows, n, "VII", PAPER_STATS_Q_PITCH);
  assert_non_null(vii);
  assert_string_equal(vii->unit, "deg");
  assert_true(isnan(vii->ode_max_abs_pitch_deg));
  assert_null(paper_stats_tables_find(rows, n, "II", PAPER_STATS_Q_X));

  /* a capacity that is too small is an error, not a silent truncation */
  assert_int_equal(
      paper_stats_tables_load(REFERENCE_DIR "/paper-tables.csv", rows, 3, &n, err, sizeof err), -1);
}

static void test_run_load_rejects_bad_files(void **unused) {
  (void)unused;
  paper_stats_run run;
  char err[256] = "";
  assert_int_equal(paper_stats_run_load(REFERENCE_DIR "/no-such-file.csv", &run, err, sizeof err),
                   -1);
  assert_non_null(strstr(err, "no-such-file.csv"));
  assert_int_equal(run.n_rows, 0);
  /* paper-tables.csv has neither run header */
  assert_int_equal(paper_stats_run_load(REFERENCE_DIR "/paper-tables.csv", &run, err, sizeof err),
                   -1);
  assert_non_null(strstr(err, "unknown header"));

  char path[] = "/tmp/cfsim-paper-stats-XXXXXX";
  FILE *f = fdopen(mkstemp(path), "w");
  assert_non_null(f);
  fputs("time_s,wb_x,wb_y,wb_z,wb_roll_deg,wb_pitch_deg,wb_yaw_deg,"
        "ode_x,ode_y,ode_z,ode_roll_deg,ode_pitch_deg,ode_yaw_deg\n"
        "0.1,1,2,3,4,5,6,7,8,9,10,11,12\n"
        "0.2,1,2,3,4,5,6,7,8,9,10,11\n",
        f);
  assert_int_equal(fclose(f), 0);
  assert_int_equal(paper_stats_run_load(path, &run, err, sizeof err), -1);
  assert_non_null(strstr(err, ":3: expected 13 fields"));
  assert_int_equal(remove(path), 0);
}

/* Checks a computed table against the paper to every printed digit. */
static void expect_table(const char *csv, const char *table_name, long rows_expected) {
  char err[256];
  paper_stats_run run;
  if (paper_stats_run_load(csv, &run, err, sizeof err) != 0) fail_msg("%s", err);
  assert_int_equal(run.n_rows, rows_expected);
  paper_stats_table computed;
  assert_int_equal(paper_stats_run_table(&run, &computed), 0);
  paper_stats_run_free(&run);

  paper_stats_table_row rows[32];
  size_t n = 0;
  if (paper_stats_tables_load(REFERENCE_DIR "/paper-tables.csv", rows, 32, &n, err, sizeof err))
    fail_msg("%s", err);
  for (int q = 0; q < PAPER_STATS_NQUANTITY; q++) {
    const paper_stats_table_row *paper =
        paper_stats_tables_find(rows, n, table_name, (paper_stats_quantity)q);
    assert_non_null(paper);
    assert_int_equal(paper->rows, rows_expected);
    const double got[3] = {computed.error[q].max_signed, computed.error[q].mean_abs,
                           computed.error[q].std_abs};
    const double want[3] = {paper->error.max_signed, paper->error.mean_abs, paper->error.std_abs};
    for (int k = 0; k < 3; k++) {
      char got_text[32], want_text[32];
      assert_int_equal(paper_stats_format_paper(got[k], got_text, sizeof got_text), 0);
      assert_int_equal(paper_stats_format_paper(want[k], want_text, sizeof want_text), 0);
      if (strcmp(got_text, want_text) != 0) {
        fail_msg("Table %s %s statistic %d: computed %s (%.6g), paper %s", table_name,
                 paper_stats_quantity_name((paper_stats_quantity)q), k, got_text, got[k],
                 want_text);
      }
    }
    char pitch_text[16], paper_pitch_text[16];
    snprintf(pitch_text, sizeof pitch_text, "%.2f", computed.ode_max_abs_pitch_deg);
    snprintf(paper_pitch_text, sizeof paper_pitch_text, "%.2f", paper->ode_max_abs_pitch_deg);
    assert_string_equal(pitch_text, paper_pitch_text);
  }
}

/* reference-line-paper2022.csv gives Table IV: x 0.353/0.172/0.114, z 0.0919/0.0238/0.0200,
 * pitch 24.7/6.84/4.36, max |ODE pitch| 31.93 */
static void test_reference_line_gives_table_iv(void **unused) {
  (void)unused;
  expect_table(REFERENCE_DIR "/reference-line-paper2022.csv", "IV", 1701);
}

/* The authors' own lemniscate log of commit f82ce74 gives Table III. */
static void test_seed_lemniscate_log_gives_table_iii(void **unused) {
  (void)unused;
  expect_table(REFERENCE_DIR "/seed-log-lemniscate-f82ce74.csv", "III", 3001);
}

/* The HEAD log does NOT give Table IV (docs/model/paper-2022.md 9: x 0.622 / 0.326 / 0.219). */
static void test_seed_head_line_log_differs_from_table_iv(void **unused) {
  (void)unused;
  char err[256];
  paper_stats_run run;
  if (paper_stats_run_load(REFERENCE_DIR "/seed-log-line-head-51f614d.csv", &run, err,
                           sizeof err) != 0)
    fail_msg("%s", err);
  assert_int_equal(run.n_rows, 1751);
  paper_stats_table t;
  assert_int_equal(paper_stats_run_table(&run, &t), 0);
  paper_stats_run_free(&run);
  char text[32];
  assert_int_equal(paper_stats_format_paper(t.error[PAPER_STATS_Q_X].max_signed, text, 32), 0);
  assert_string_equal(text, "0.622");
  assert_int_equal(paper_stats_format_paper(t.error[PAPER_STATS_Q_X].mean_abs, text, 32), 0);
  assert_string_equal(text, "0.326");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_error_statistics_by_hand),
      cmocka_unit_test(test_max_error_is_signed),
      cmocka_unit_test(test_rejects_empty_input),
      cmocka_unit_test(test_format_three_significant_digits),
      cmocka_unit_test(test_tables_load),
      cmocka_unit_test(test_run_load_rejects_bad_files),
      cmocka_unit_test(test_reference_line_gives_table_iv),
      cmocka_unit_test(test_seed_lemniscate_log_gives_table_iii),
      cmocka_unit_test(test_seed_head_line_log_differs_from_table_iv),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
