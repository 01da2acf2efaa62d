/* cfs_version: what every cfsim program answers to -h, --help and --version, the same way.
 *
 * --version prints one line: the program, the cfsim version, the git revision the build came
 * from and the IDL type hash (participants built from another IDL cannot join a run). Usage goes
 * to stdout for -h/--help (exit 0) and to stderr for a usage error (exit 2). */
#ifndef CFS_VERSION_H
#define CFS_VERSION_H

#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* "cfsim-physics (cfsim 0.1.0, git 1a2b3c4, IDL type hash 0123456789abcdef)" and a newline. */
void cfs_version_print(FILE *out, const char *program);

/* For programs with their own parser: if an argument is exactly -h or --help, prints usage(stdout)
 * and returns 0; if --version, prints the version line and returns 0; else -1 (go on). */
int cfs_version_standard_options(int argc, char **argv, const char *program,
                                 void (*usage)(FILE *out));

/* The name a usage line shows: the ./cfsim command that ran this program ($CFSIM_COMMAND, which
 * ./cfsim sets and this consumes, so programs started from here see their own names), else
 * program (an installed program is run by its own name). */
const char *cfs_version_command(const char *program);

#ifdef __cplusplus
}
#endif

#endif
