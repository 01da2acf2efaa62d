/* cfs_time: wall-clock helpers (monotonic). Simulation time never uses these. */
#ifndef CFS_TIME_H
#define CFS_TIME_H

#include <time.h>

static inline double cfs_now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Sleeps until cfs_now_s() >= t_s (at once if that is past); a signal's wake-up sleeps on. */
static inline void cfs_sleep_until(double t_s) {
  double d;
  while ((d = t_s - cfs_now_s()) > 0) {
    struct timespec ts = {(time_t)d, (long)((d - (double)(time_t)d) * 1e9)};
    nanosleep(&ts, NULL);
  }
}

#endif
