/* cfs_time: wall-clock helpers (monotonic). Simulation time never uses these. */
#ifndef CFS_TIME_H
#define CFS_TIME_H

#include <time.h>

static inline double cfs_now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#endif
