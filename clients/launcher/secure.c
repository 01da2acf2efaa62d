/* secure: --secure (secure.h). */
#include "secure.h"

#include <stdio.h>
#include <string.h>

#include "cfs_build.h"
#include "supervise.h"

int secure_prepare(const char *dir, const cfs_lineup *lineup, char *err, size_t errlen) {
  char script[1024], out[700];
  snprintf(script, sizeof script, "%s/qos/secure/cfsim-secure.sh", CFS_SOURCE_DIR);
  snprintf(out, sizeof out, "%s/secure", dir);
  char *argv[CFS_MAX_LINEUP + 5] = {"bash", script, out, "timemaster"};
  int k = 4;
  for (int i = 0; i < lineup->n; i++) {
    int seen = 0;
    for (int j = 3; j < k && !seen; j++)
      seen = strcmp(argv[j], lineup->e[i].role) == 0;
    if (!seen) argv[k++] = (char *)lineup->e[i].role;
  }
  argv[k] = NULL;
  if (sup_run_to_end(argv) != 0) {
    snprintf(err, errlen, "--secure: cannot make the security material in %s (%s failed)", out,
             script);
    return -1;
  }
  return 0;
}

int secure_uri(char *out, size_t outlen, const char *run_uri, const char *dir_abs,
               const char *role) {
  int n = snprintf(out, outlen, "%s,file://%s/secure/%s/cyclonedds.xml", run_uri, dir_abs, role);
  return n > 0 && (size_t)n < outlen ? 0 : -1;
}
