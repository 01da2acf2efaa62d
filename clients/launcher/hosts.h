/* hosts: a multi-host run (--hosts FILE). FILE has one line per host (qos/README.md):
 *   name  address  participant[,participant...]  [interface]
 * participants by name or role ("timemaster" for the time-master); interface "auto" or a NIC
 * name (default: the interface that holds address). Each host gets DIR/cyclonedds-NAME.xml
 * from qos/lan.xml.in, listing every host's address as a unicast peer, and its processes start
 * over ssh with a quoted shell command (or are printed, --print). */
#ifndef CFS_LAUNCH_HOSTS_H
#define CFS_LAUNCH_HOSTS_H

#include <stddef.h>
#include <sys/types.h>

#include "cfs_run.h"

#define MAX_HOSTS 32

typedef struct {
  char name[64];
  char address[128];
  char interface[64];
  char config[700]; /* its Cyclone configuration, absolute path */
} run_host;

typedef struct {
  int n;
  run_host h[MAX_HOSTS];
  int master;             /* host of the time-master */
  int of[CFS_MAX_LINEUP]; /* host of each lineup entry */
} host_plan;

/* Read FILE and place every process of the lineup on a host. 0, or -1 with err naming the file
 * and line. */
int hosts_load(const char *file, const cfs_lineup *lineup, host_plan *hp, char *err, size_t errlen);
/* DIR/cyclonedds-NAME.xml for every host: its interface, every host a unicast peer. */
int hosts_write_configs(host_plan *hp, const char *datadir, const char *dir, const char *tag,
                        const char *whc, char *err, size_t errlen);

/* Append s to the shell command out as one word: as it is if it is a plain word, else
 * single-quoted (a ' inside becomes '\''). */
void shell_word(char *out, size_t outlen, const char *s);
/* The shell command that starts argv on host h (the same paths on every host): cd DIR, its
 * CYCLONEDDS_URI, exec argv. 0, or -1 when it does not fit outlen. */
int host_command(char *out, size_t outlen, const char *dir, const run_host *h, char *const argv[]);

/* How the processes of a run start: as children here, or on their hosts (--hosts), over ssh or
 * as printed commands (--print). */
typedef struct {
  const host_plan *hp; /* NULL: every process a child of this launcher */
  int print_only;
  const char *dir;
  int n_cmds;
  int cmd_host[CFS_MAX_LINEUP + 1];
  char cmd_name[CFS_MAX_LINEUP + 1][64];
  char cmd[CFS_MAX_LINEUP + 1][2048];
} process_start;

/* Start one process (host: its index in ps->hp). keep_fd: stays open in a local child (the
 * time-master's report pipe). Its pid, 0 when only printed, -1 with errno. */
pid_t start_process(process_start *ps, int host, const char *name, char *const argv[],
                    const char *dds_uri, int keep_fd);
/* --print: per host, the commands that start its processes by hand. */
void print_host_commands(const process_start *ps, const char *scenario_name,
                         double start_timeout_s);
/* The run directory (scenario and per-host configurations) to the same path on every host. */
int copy_run_dir(const host_plan *hp, const char *dir, const char *scn, char *err, size_t errlen);

#endif
