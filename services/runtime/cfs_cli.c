/* cfs_cli: the shared command line of the participant programs (cfs_cli.h). */
#include "cfs_cli.h"

#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "cfs_run.h"
#include "cfs_version.h"

#define MAX_SETS 64
#define MAX_OPTIONS 16
#define OPT_SCENARIO 1000
#define OPT_SET 1001
#define OPT_HELP 1002
#define OPT_VERSION 1003

static void print_usage(FILE *out, const cfs_cli *cli) {
  fprintf(out, "usage: %s %s%s", cli->program, cli->usage,
          cli->usage[0] && cli->usage[strlen(cli->usage) - 1] == '\n' ? "" : "\n");
  fprintf(out, "  -h, --help     this text\n"
               "  --version      cfsim version, git revision and IDL type hash\n");
}

void cfs_cli_usage(const cfs_cli *cli) {
  print_usage(stderr, cli);
}

int cfs_cli_parse(const cfs_cli *cli, int argc, char **argv, cfs_scenario *sc,
                  int *scenario_given) {
  memset(sc, 0, sizeof *sc);
  if (scenario_given) *scenario_given = 0;
  if (cli->n_options > MAX_OPTIONS) {
    fprintf(stderr, "%s: too many options in its table\n", cli->program);
    return CFS_EXIT_USAGE;
  }
  struct option opts[MAX_OPTIONS + 5];
  int n = 0;
  opts[n++] = (struct option){"scenario", required_argument, 0, OPT_SCENARIO};
  opts[n++] = (struct option){"set", required_argument, 0, OPT_SET};
  opts[n++] = (struct option){"help", no_argument, 0, OPT_HELP};
  opts[n++] = (struct option){"version", no_argument, 0, OPT_VERSION};
  for (int i = 0; i < cli->n_options; i++)
    opts[n++] = (struct option){
        cli->options[i].name, cli->options[i].takes_value ? required_argument : no_argument, 0, i};
  opts[n] = (struct option){0, 0, 0, 0};
  const char *scenario = NULL, *sets[MAX_SETS];
  int n_sets = 0, c;
  optind = 1;
  while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
    if (c >= 0 && c < cli->n_options) {
      *cli->options[c].value = cli->options[c].takes_value ? optarg : "1";
    } else if (c == OPT_SCENARIO) {
      scenario = optarg;
    } else if (c == OPT_SET) {
      if (n_sets == MAX_SETS) {
        fprintf(stderr, "%s: too many --set options (at most %d)\n", cli->program, MAX_SETS);
        return CFS_EXIT_USAGE;
      }
      sets[n_sets++] = optarg;
    } else if (c == OPT_HELP || c == 'h') {
      print_usage(stdout, cli);
      return CFS_EXIT_OK;
    } else if (c == OPT_VERSION) {
      cfs_version_print(stdout, cli->program);
      return CFS_EXIT_OK;
    } else {
      cfs_cli_usage(cli); /* getopt named the option */
      return CFS_EXIT_USAGE;
    }
  }
  if (optind != argc) {
    fprintf(stderr, "%s: unexpected argument '%s'\n", cli->program, argv[optind]);
    cfs_cli_usage(cli);
    return CFS_EXIT_USAGE;
  }
  if (!scenario) {
    if (cli->scenario_optional && n_sets == 0) return -1;
    if (cli->scenario_optional) fprintf(stderr, "%s: --set needs --scenario\n", cli->program);
    cfs_cli_usage(cli);
    return CFS_EXIT_USAGE;
  }
  char err[1024];
  if (cfs_scenario_load(sc, scenario, err, sizeof err) != 0) {
    fprintf(stderr, "%s: %s\n", cli->program, err);
    return CFS_EXIT_USAGE;
  }
  for (int i = 0; i < n_sets; i++)
    if (cfs_scenario_set(sc, sets[i], err, sizeof err) != 0) {
      fprintf(stderr, "%s: %s\n", cli->program, err);
      cfs_scenario_free(sc);
      memset(sc, 0, sizeof *sc);
      return CFS_EXIT_USAGE;
    }
  if (scenario_given) *scenario_given = 1;
  return -1;
}
