/* cfs_version: --version, -h/--help and the name usage shows (cfs_version.h). */
#include "cfs_version.h"

#include <stdlib.h>
#include <string.h>

#include "cfs_build.h"
#include "cfs_revision.h"

void cfs_version_print(FILE *out, const char *program) {
  fprintf(out, "%s (cfsim %s, git %s, IDL type hash %016llx)\n", program, CFS_BUILD_VERSION,
          CFS_GIT_REVISION, (unsigned long long)CFS_TYPE_HASH);
}

int cfs_version_standard_options(int argc, char **argv, const char *program,
                                 void (*usage)(FILE *out)) {
  (void)cfs_version_command(program); /* taken now: the programs this one starts use their own */
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
      usage(stdout);
      return 0;
    }
    if (strcmp(argv[i], "--version") == 0) {
      cfs_version_print(stdout, program);
      return 0;
    }
  }
  return -1;
}

const char *cfs_version_command(const char *program) {
  static char command[64];
  const char *env = getenv("CFSIM_COMMAND");
  if (env && *env && !command[0]) {
    snprintf(command, sizeof command, "%s", env);
    unsetenv("CFSIM_COMMAND");
  }
  return command[0] ? command : program;
}
