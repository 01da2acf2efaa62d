/* Shared by the log tests: a private temporary directory per test and small file helpers. */
#ifndef LOG_FIXTURE_H
#define LOG_FIXTURE_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct {
  char dir[64];
  char path[128]; /* scratch: the last path built by fixture_path */
} log_fixture;

static inline int fixture_setup(void **state) {
  log_fixture *f = calloc(1, sizeof *f);
  if (f == NULL) return -1;
  snprintf(f->dir, sizeof f->dir, "/tmp/cfs_log_test.XXXXXX");
  if (mkdtemp(f->dir) == NULL) {
    free(f);
    return -1;
  }
  *state = f;
  return 0;
}

/* Removes every file the test made, then the directory. */
static inline int fixture_teardown(void **state) {
  log_fixture *f = *state;
  DIR *d = opendir(f->dir);
  if (d == NULL) return -1;
  struct dirent *e;
  char p[192];
  while ((e = readdir(d)) != NULL) {
    if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
    snprintf(p, sizeof p, "%s/%s", f->dir, e->d_name);
    unlink(p);
  }
  closedir(d);
  int rc = rmdir(f->dir);
  free(f);
  return rc;
}

static inline const char *fixture_path(log_fixture *f, const char *name) {
  snprintf(f->path, sizeof f->path, "%s/%s", f->dir, name);
  return f->path;
}

/* Whole file into a malloc'd buffer; fails the test on error. */
static inline unsigned char *read_all(const char *path, size_t *size) {
  FILE *fp = fopen(path, "rb");
  assert_non_null(fp);
  assert_int_equal(fseek(fp, 0, SEEK_END), 0);
  long n = ftell(fp);
  assert_true(n >= 0);
  assert_int_equal(fseek(fp, 0, SEEK_SET), 0);
  unsigned char *buf = malloc((size_t)n + 1);
  assert_non_null(buf);
  assert_int_equal(fread(buf, 1, (size_t)n, fp), (size_t)n);
  assert_int_equal(fclose(fp), 0);
  *size = (size_t)n;
  return buf;
}

static inline void write_all(const char *path, const unsigned char *data, size_t size) {
  FILE *fp = fopen(path, "wb");
  assert_non_null(fp);
  assert_int_equal(fwrite(data, 1, size, fp), size);
  assert_int_equal(fclose(fp), 0);
}

#endif
