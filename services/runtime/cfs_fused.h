/* cfs_fused: run every participant of a scenario in one process, with no DDS, in the same tick
 * order and with the same log as the distributed run (see cfs_fused.c). */
#ifndef CFS_FUSED_H
#define CFS_FUSED_H

#include "cfs_participant.h"

typedef struct {
  uint32_t base_rate_hz;
  int64_t end_tick;
  double wall_s; /* stepping only, without set-up */
} cfs_fused_result;

/* parts: the participants (not the recorder); lineup: the run's full lineup, for the log header.
 * log_path NULL: no log. Returns 0, or -1 with err. */
int cfs_exec_fused(cfs_participant *parts, int n_parts, const cfs_scenario *sc,
                   const cfs_run_params *run, const cfs_lineup *lineup, const char *log_path,
                   cfs_fused_result *res, char *err, size_t errlen);

#endif
