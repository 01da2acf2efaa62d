/* options: the launcher's command line (options.h). */
#include "options.h"

#include <getopt.h>
#include <string.h>

#include "cfs_run.h"
#include "cfs_version.h"

#define ME "cfsim run"

void launch_usage(FILE *out) {
  fprintf(out,
          "usage: %s NAME|FILE [--out DIR] [--set key=value]... [--window N]\n"
          "                   [--realtime F] [--isolate] [--fused] [--hosts FILE [--print]]\n"
          "                   [--secure] [--open] [--external P]\n"
          "  NAME is a built-in scenario (e.g. paper/line), FILE a scenario YAML file.\n"
          "  --out DIR      run directory (default out/<scenario>): run.cbor, summary.json\n"
          "  --set k=v      override a parameter (e.g. physics.mass=0.03303)\n"
          "  --window N     lockstep window in periods of the fastest participant (1 = strict)\n"
          "  --realtime F   pace to wall clock x F (0: as fast as possible)\n"
          "  --isolate      run inside a private network namespace (loopback only)\n"
          "  --fused        every participant in this process, no DDS (same results)\n"
          "  --hosts FILE   across machines: FILE places each process on a host (qos/README.md);\n"
          "                 starts them there over ssh\n"
          "  --print        with --hosts: write the per-host configurations and print the\n"
          "                 commands to start each host's processes by hand\n"
          "  --open         no discovery tag, so other DDS vendors' programs (which send none)\n"
          "                 can join, e.g. observers (README: external DDS clients)\n"
          "  --external P   do not start participant P (a name or a role): another program\n"
          "                 (e.g. another DDS vendor's client) takes its place; implies --open\n"
          "  --secure       DDS Security: every process authenticates with its role's\n"
          "                 certificate, all topics encrypted and access-controlled\n"
          "                 (material in DIR/secure, made once by qos/secure/cfsim-secure.sh)\n"
          "Exit status: 0 completed, 1 error, 2 bad input, 3 the run was aborted.\n",
          cfs_version_command("cfsim-launch"));
}

static int usage_error(const char *message) {
  if (message)
    fprintf(stderr, ME ": %s\n", message);
  else
    launch_usage(stderr);
  return CFS_EXIT_USAGE;
}

/* One more --set, with the option it came from (--set, --window, --realtime) for its errors. */
static void add_set(launch_options *o, const char *where, char *set) {
  o->set_where[o->n_sets] = where;
  o->sets[o->n_sets++] = set;
}

int launch_options_parse(launch_options *o, int argc, char **argv) {
  memset(o, 0, sizeof *o);
  static const struct option opts[] = {{"out", required_argument, 0, 'o'},
                                       {"set", required_argument, 0, 's'},
                                       {"window", required_argument, 0, 'w'},
                                       {"realtime", required_argument, 0, 'r'},
                                       {"isolate", no_argument, 0, 'i'},
                                       {"fused", no_argument, 0, 'f'},
                                       {"hosts", required_argument, 0, 'H'},
                                       {"print", no_argument, 0, 'P'},
                                       {"external", required_argument, 0, 'x'},
                                       {"open", no_argument, 0, 'O'},
                                       {"secure", no_argument, 0, 'S'},
                                       {"help", no_argument, 0, 'h'},
                                       {0, 0, 0, 0}};
  int c;
  while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
    if ((c == 's' || c == 'w' || c == 'r') && o->n_sets >= LAUNCH_MAX_SETS - 2)
      return usage_error("too many --set options");
    switch (c) {
    case 'o':
      o->out_dir = optarg;
      break;
    case 's':
      add_set(o, "--set", optarg);
      break;
    case 'w':
      snprintf(o->window_set, sizeof o->window_set, "run.window=%s", optarg);
      add_set(o, "--window", o->window_set);
      break;
    case 'r':
      snprintf(o->realtime_set, sizeof o->realtime_set, "run.realtime=%s", optarg);
      add_set(o, "--realtime", o->realtime_set);
      break;
    case 'i':
      o->isolate = 1;
      break;
    case 'f':
      o->fused = 1;
      break;
    case 'H':
      o->hosts_file = optarg;
      break;
    case 'P':
      o->print_only = 1;
      break;
    case 'x':
      if (o->n_external == LAUNCH_MAX_EXTERNAL) return usage_error("too many --external options");
      o->external[o->n_external++] = optarg;
      o->open_run = 1;
      break;
    case 'O':
      o->open_run = 1;
      break;
    case 'S':
      o->secure = 1;
      break;
    case 'h':
      launch_usage(stdout);
      return CFS_EXIT_OK;
    default:
      return usage_error(NULL);
    }
  }
  if (optind != argc - 1) return usage_error(NULL);
  o->scenario = argv[optind];
  if ((o->print_only && !o->hosts_file) || (o->hosts_file && (o->isolate || o->fused)))
    return usage_error("--print needs --hosts; --hosts excludes --isolate and --fused");
  /* an external program must share the launcher's network and cannot run fused */
  if (o->open_run && (o->hosts_file || o->isolate || o->fused))
    return usage_error("--open and --external exclude --hosts, --isolate and --fused");
  /* --fused has no DDS; across hosts the material would have to be copied (not done) */
  if (o->secure && (o->fused || o->hosts_file))
    return usage_error("--secure excludes --fused and --hosts");
  return -1;
}
