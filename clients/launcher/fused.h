/* fused: --fused, every participant in the launcher's process, no DDS; same tick order, same
 * log (cfs_fused.h). */
#ifndef CFS_LAUNCH_FUSED_H
#define CFS_LAUNCH_FUSED_H

#include "rundir.h"

/* Run it and write summary.json; the exit code (failures reported on stderr). */
int launch_fused(const launch_run *r);

#endif
