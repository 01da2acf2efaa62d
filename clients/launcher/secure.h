/* secure: --secure, DDS Security for a local run: every role's identity, permissions and
 * plugins in DIR/secure (made by qos/secure/cfsim-secure.sh). */
#ifndef CFS_LAUNCH_SECURE_H
#define CFS_LAUNCH_SECURE_H

#include <stddef.h>

#include "cfs_run.h"

/* The material for the time-master and every role of the lineup in DIR/secure (the script
 * keeps what is already there and valid). dir is absolute. 0, or -1 with err. */
int secure_prepare(const char *dir, const cfs_lineup *lineup, char *err, size_t errlen);
/* A role's CYCLONEDDS_URI: the run's configuration plus the role's security configuration
 * (Cyclone merges the list). 0, or -1 when it does not fit. */
int secure_uri(char *out, size_t outlen, const char *run_uri, const char *dir_abs,
               const char *role);

#endif
