/* Shared helper of the firmware tests: cmocka 1.1 has no double-precision comparison. */
#ifndef FW_TEST_H
#define FW_TEST_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>

/* Fails unless |actual - expected| <= tol (a NaN always fails). */
#define assert_near(actual, expected, tol)                                                         \
  fw_assert_near((actual), (expected), (tol), #actual, __FILE__, __LINE__)

static inline void fw_assert_near(double actual, double expected, double tol, const char *expr,
                                  const char *file, int line) {
  if (!(fabs(actual - expected) <= tol)) {
    print_error("%s = %.12g, expected %.12g +- %g\n", expr, actual, expected, tol);
    _fail(file, line);
  }
}

#endif
