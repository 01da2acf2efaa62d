/* options: the launcher's command line (`./cfsim run --help`). */
#ifndef CFS_LAUNCH_OPTIONS_H
#define CFS_LAUNCH_OPTIONS_H

#include <stdio.h>

#include "cfs_scenario.h"

#define LAUNCH_MAX_SETS 80
#define LAUNCH_MAX_EXTERNAL 8

typedef struct {
  const char *scenario; /* a built-in name or a YAML file */
  const char *out_dir;  /* NULL: out/<scenario> */
  /* --set, --window and --realtime in command-line order, each with the option it came from */
  char *sets[LAUNCH_MAX_SETS];
  const char *set_where[LAUNCH_MAX_SETS];
  int n_sets;
  char window_set[CFS_SCN_VALLEN + 16], realtime_set[CFS_SCN_VALLEN + 16];
  int isolate, fused, print_only, secure;
  int open_run; /* no discovery tag (--open, --external) */
  const char *hosts_file;
  const char *external[LAUNCH_MAX_EXTERNAL];
  int n_external;
} launch_options;

void launch_usage(FILE *out);
/* Parse argv into *o. -1: go on; else the exit code (0 after --help, CFS_EXIT_USAGE after a
 * usage error, already reported). */
int launch_options_parse(launch_options *o, int argc, char **argv);

#endif
