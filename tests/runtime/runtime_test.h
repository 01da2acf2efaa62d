/* Shared helpers of the runtime unit tests: cmocka includes, temporary scenario files and
 * substring assertions. */
#ifndef RUNTIME_TEST_H
#define RUNTIME_TEST_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Fails unless needle occurs in haystack (prints both). */
#define assert_contains(haystack, needle)                                                          \
  runtime_assert_contains((haystack), (needle), __FILE__, __LINE__)

static inline void runtime_assert_contains(const char *haystack, const char *needle,
                                           const char *file, int line) {
  if (!strstr(haystack, needle)) {
    print_error("'%s' does not contain '%s'\n", haystack, needle);
    _fail(file, line);
  }
}

/* Writes text to a fresh file /tmp/cfsim-rt-XXXXXX (the loader takes any file name); its name
 * goes to path. The caller unlinks it. */
static inline void write_temp_yaml(const char *text, char *path, size_t pathlen) {
  assert_true(pathlen > 32);
  snprintf(path, pathlen, "/tmp/cfsim-rt-XXXXXX");
  int fd = mkstemp(path);
  assert_true(fd >= 0);
  size_t len = strlen(text);
  assert_int_equal(write(fd, text, len), (ssize_t)len);
  assert_int_equal(close(fd), 0);
}

#endif
