/* cfs_cli: the command line every cfsim participant program shares.
 *
 * --scenario NAME|FILE, --set key=value (repeatable, applied in order after the scenario
 * loads), -h/--help (usage on stdout), --version (cfs_version.h), and the program's own options
 * from a table. Arguments that are not options
 * are refused. */
#ifndef CFS_CLI_H
#define CFS_CLI_H

#include "cfs_scenario.h"

typedef struct {
  const char *name;   /* long option without the dashes: "log" for --log FILE */
  int takes_value;    /* 1: --name VALUE; 0: a flag, whose value becomes "1" */
  const char **value; /* set when given (left as it is otherwise: the default) */
} cfs_cli_option;

typedef struct {
  const char *program;           /* "cfsim-recorder": the prefix of every message */
  const char *usage;             /* printed after "usage: PROGRAM " (may span lines) */
  const cfs_cli_option *options; /* the program's own options */
  int n_options;
  int scenario_optional; /* 1: running without --scenario is allowed (*sc is then empty) */
} cfs_cli;

/* Parses argv and loads the scenario with every --set into *sc. Returns -1 when the program
 * goes on (it frees *sc), else the exit code: CFS_EXIT_OK after --help or --version,
 * CFS_EXIT_USAGE after a usage, scenario or --set error (message printed). *scenario_given, if
 * not NULL, tells whether --scenario was given. */
int cfs_cli_parse(const cfs_cli *cli, int argc, char **argv, cfs_scenario *sc, int *scenario_given);

/* The usage line on stderr. */
void cfs_cli_usage(const cfs_cli *cli);

#endif
