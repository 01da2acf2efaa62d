/* run_compare: the paper statistics between two synthetic run logs with differences chosen so
 * the results are known by hand, and the errors for runs that cannot be compared row by row. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cfs_log.h"
#include "run_compare.h"

#define MAX_ROWS 8

/* A synthetic run: vehicle 0's state at every 240 Hz row, written at base rate 240 * tpr Hz. */
typedef struct {
  int rows;
  int ticks_per_row;
  const char *exit_text;  /* trailer exit */
  double x[MAX_ROWS + 1]; /* row 0 is the initial state at tick 0 */
  double z[MAX_ROWS + 1];
  double pitch[MAX_ROWS + 1];
} synthetic_run;

typedef struct {
  char dir[64];
  char path[128];
} fixture;

static int setup(void **state) {
  fixture *f = calloc(1, sizeof *f);
  if (f == NULL) return -1;
  snprintf(f->dir, sizeof f->dir, "/tmp/cfs_compare_test.XXXXXX");
  if (mkdtemp(f->dir) == NULL) {
    free(f);
    return -1;
  }
  *state = f;
  return 0;
}

static int teardown(void **state) {
  fixture *f = *state;
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", f->dir);
  int rc = system(cmd);
  free(f);
  return rc == 0 ? 0 : -1;
}

static const char *path_in(fixture *f, const char *name) {
  snprintf(f->path, sizeof f->path, "%s/%s", f->dir, name);
  return f->path;
}

static void write_run(const char *path, const synthetic_run *run) {
  static const cfs_log_topic topics[] = {{"state", "cfsim::State", 1}};
  const uint32_t base_rate_hz = 240u * (uint32_t)run->ticks_per_row;
  const int64_t end_tick = (int64_t)run->rows * run->ticks_per_row;
  cfs_log_header h = {.run_id = "synthetic",
                      .scenario = "test/compare",
                      .seed = 1,
                      .base_rate_hz = base_rate_hz,
                      .end_tick = end_tick,
                      .topics = topics,
                      .n_topics = 1};
  char err[256];
  cfs_log_writer *w = cfs_log_writer_open(path, &h, err, sizeof err);
  assert_non_null(w);
  for (int m = 0; m <= run->rows; m++) {
    cfs_log_sample s;
    memset(&s, 0, sizeof s);
    snprintf(s.topic, sizeof s.topic, "state");
    snprintf(s.writer, sizeof s.writer, "physics");
    s.tick = (int64_t)m * run->ticks_per_row;
    const double pos[3] = {run->x[m], 0.0, run->z[m]}, rpy[3] = {0.0, run->pitch[m], 0.0};
    assert_int_equal(cfs_log_sample_add(&s, "pos_m", pos, 3), 0);
    assert_int_equal(cfs_log_sample_add(&s, "rpy_deg", rpy, 3), 0);
    assert_int_equal(cfs_log_write_sample(w, &s), 0);
  }
  cfs_log_trailer t;
  memset(&t, 0, sizeof t);
  snprintf(t.exit, sizeof t.exit, "%s", run->exit_text);
  t.last_complete_tick = end_tick;
  assert_int_equal(cfs_log_writer_close(w, &t, err, sizeof err), 0);
}

/* Rows 1..4 of run A and run B; row 0 (tick 0) is not a row and must not count. The
 * differences A - B per row:
 *   x:     1, -3,  1,  3   -> max 3,    |d| mean 2,   std 1
 *   z:   0.5, 0.5, -0.5, -0.5 -> max 0.5, |d| mean 0.5, std 0
 *   pitch: -2, -2, -2, -2  -> max -2 (the signed maximum, not max |d|), mean 2, std 0 */
static synthetic_run run_a(void) {
  synthetic_run r = {.rows = 4, .ticks_per_row = 5, .exit_text = "completed"};
  const double x[] = {100, 1, 0, 2, 5}, z[] = {100, 2.5, 2.5, 1.5, 1.5};
  const double p[] = {100, -10, 4, 20, 1};
  memcpy(r.x, x, sizeof x);
  memcpy(r.z, z, sizeof z);
  memcpy(r.pitch, p, sizeof p);
  return r;
}

static synthetic_run run_b(void) {
  synthetic_run r = {.rows = 4, .ticks_per_row = 5, .exit_text = "completed"};
  const double x[] = {-100, 0, 3, 1, 2}, z[] = {-100, 2, 2, 2, 2};
  const double p[] = {-100, -8, 6, 22, 3};
  memcpy(r.x, x, sizeof x);
  memcpy(r.z, z, sizeof z);
  memcpy(r.pitch, p, sizeof p);
  return r;
}

static void test_statistics_by_hand(void **state) {
  fixture *f = *state;
  const synthetic_run a = run_a(), b = run_b();
  assert_int_equal(mkdir(path_in(f, "a"), 0755), 0);
  write_run(path_in(f, "a/run.cbor"), &a);
  write_run(path_in(f, "b.cbor"), &b);

  char err[1024];
  cfs_export_rows ra, rb;
  /* a run directory and a bare log file both work */
  assert_int_equal(run_compare_load(path_in(f, "a"), &ra, err, sizeof err), 0);
  assert_int_equal(run_compare_load(path_in(f, "b.cbor"), &rb, err, sizeof err), 0);
  run_compare_result r;
  assert_int_equal(run_compare_rows(&ra, "a", &rb, "b", &r, err, sizeof err), 0);
  assert_int_equal(r.rows, 4);
  const paper_stats_error *x = &r.error[PAPER_STATS_Q_X], *z = &r.error[PAPER_STATS_Q_Z];
  const paper_stats_error *p = &r.error[PAPER_STATS_Q_PITCH];
  assert_true(x->max_signed == 3.0 && x->mean_abs == 2.0 && x->std_abs == 1.0);
  assert_true(z->max_signed == 0.5 && z->mean_abs == 0.5 && z->std_abs == 0.0);
  assert_true(p->max_signed == -2.0 && p->mean_abs == 2.0 && p->std_abs == 0.0);
  /* rows only: the +-100 at tick 0 is not a row */
  assert_true(r.max_abs_pitch_deg[0] == 20.0);
  assert_true(r.max_abs_pitch_deg[1] == 22.0);
  cfs_export_rows_free(&ra);
  cfs_export_rows_free(&rb);
}

static void test_row_count_mismatch_names_both(void **state) {
  fixture *f = *state;
  synthetic_run a = run_a(), c = run_b();
  c.rows = 5;
  c.x[5] = c.z[5] = c.pitch[5] = 0.0;
  write_run(path_in(f, "a.cbor"), &a);
  write_run(path_in(f, "c.cbor"), &c);
  char err[1024];
  cfs_export_rows ra, rc;
  assert_int_equal(run_compare_load(path_in(f, "a.cbor"), &ra, err, sizeof err), 0);
  assert_int_equal(run_compare_load(path_in(f, "c.cbor"), &rc, err, sizeof err), 0);
  run_compare_result r;
  assert_int_equal(run_compare_rows(&ra, "RUN_A", &rc, "RUN_C", &r, err, sizeof err), -1);
  assert_non_null(strstr(err, "different row counts"));
  assert_non_null(strstr(err, "RUN_A 4 rows"));
  assert_non_null(strstr(err, "RUN_C 5 rows"));
  cfs_export_rows_free(&ra);
  cfs_export_rows_free(&rc);
}

static void test_rate_mismatch_names_both(void **state) {
  fixture *f = *state;
  synthetic_run a = run_a(), d = run_b();
  d.ticks_per_row = 2; /* 480 Hz base rate, the same 4 rows */
  write_run(path_in(f, "a.cbor"), &a);
  write_run(path_in(f, "d.cbor"), &d);
  char err[1024];
  cfs_export_rows ra, rd;
  assert_int_equal(run_compare_load(path_in(f, "a.cbor"), &ra, err, sizeof err), 0);
  assert_int_equal(run_compare_load(path_in(f, "d.cbor"), &rd, err, sizeof err), 0);
  assert_int_equal(rd.rows, 4);
  run_compare_result r;
  assert_int_equal(run_compare_rows(&ra, "RUN_A", &rd, "RUN_D", &r, err, sizeof err), -1);
  assert_non_null(strstr(err, "RUN_A 1200 Hz"));
  assert_non_null(strstr(err, "RUN_D 480 Hz"));
  cfs_export_rows_free(&ra);
  cfs_export_rows_free(&rd);
}

static void test_truncated_log_is_an_error_naming_the_file(void **state) {
  fixture *f = *state;
  const synthetic_run a = run_a();
  char whole[128], cut[128];
  snprintf(whole, sizeof whole, "%s", path_in(f, "whole.cbor"));
  snprintf(cut, sizeof cut, "%s", path_in(f, "cut.cbor"));
  write_run(whole, &a);
  struct stat st;
  assert_int_equal(stat(whole, &st), 0);
  /* drop the trailer and part of the last sample: the prefix still has rows to export */
  FILE *in = fopen(whole, "rb"), *out = fopen(cut, "wb");
  assert_non_null(in);
  assert_non_null(out);
  char *buf = malloc((size_t)st.st_size);
  assert_non_null(buf);
  assert_int_equal(fread(buf, 1, (size_t)st.st_size, in), (size_t)st.st_size);
  const size_t keep = (size_t)st.st_size * 3 / 4;
  assert_int_equal(fwrite(buf, 1, keep, out), keep);
  free(buf);
  assert_int_equal(fclose(in), 0);
  assert_int_equal(fclose(out), 0);

  char err[1024];
  cfs_export_rows rows;
  assert_int_equal(run_compare_load(cut, &rows, err, sizeof err), -1);
  assert_non_null(strstr(err, cut));
  assert_non_null(strstr(err, "not whole"));
}

static void test_aborted_run_is_an_error(void **state) {
  fixture *f = *state;
  synthetic_run a = run_a();
  a.exit_text = "aborted: participant 'physics' stalled";
  write_run(path_in(f, "aborted.cbor"), &a);
  char err[1024];
  cfs_export_rows rows;
  assert_int_equal(run_compare_load(path_in(f, "aborted.cbor"), &rows, err, sizeof err), -1);
  assert_non_null(strstr(err, "did not complete"));
  assert_non_null(strstr(err, "stalled"));
}

static void test_missing_run_is_an_error(void **state) {
  fixture *f = *state;
  char err[1024];
  cfs_export_rows rows;
  assert_int_equal(run_compare_load(path_in(f, "nothing-here"), &rows, err, sizeof err), -1);
  assert_non_null(strstr(err, "nothing-here"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_statistics_by_hand, setup, teardown),
      cmocka_unit_test_setup_teardown(test_row_count_mismatch_names_both, setup, teardown),
      cmocka_unit_test_setup_teardown(test_rate_mismatch_names_both, setup, teardown),
      cmocka_unit_test_setup_teardown(test_truncated_log_is_an_error_naming_the_file, setup,
                                      teardown),
      cmocka_unit_test_setup_teardown(test_aborted_run_is_an_error, setup, teardown),
      cmocka_unit_test_setup_teardown(test_missing_run_is_an_error, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
