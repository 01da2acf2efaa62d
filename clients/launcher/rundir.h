/* rundir: a run's configuration (scenario, parameters, lineup) and its run directory (resolved
 * scenario, a Cyclone configuration with a discovery tag unique to the run, the paths every
 * process is given). */
#ifndef CFS_LAUNCH_RUNDIR_H
#define CFS_LAUNCH_RUNDIR_H

#include <stddef.h>

#include "cfs_run.h"
#include "cfs_scenario.h"
#include "options.h"

typedef struct {
  cfs_scenario sc;
  int sc_loaded; /* sc must be freed */
  cfs_run_params run;
  cfs_lineup lineup;
  char bindir[512];      /* the programs: beside the launcher */
  char datadir[600];     /* configuration templates and built-in scenarios */
  size_t largest_sample; /* bytes of the largest DDS type: sizes the writer histories */
  /* the run directory and what is in it */
  char dir[512];
  char scn[700], summary[700], logp[700], cfg[700];
  char dds_uri[700]; /* CYCLONEDDS_URI of a local run ("": --hosts, each host has its own) */
  char run_id[64];
  char tag[80]; /* discovery tag ("": an open run) */
  char whc[32]; /* writer history mark for the templates, e.g. "65536 B" */
} launch_run;

/* One text substitution of a configuration template. */
typedef struct {
  const char *key;   /* e.g. "@TAG@" */
  const char *value; /* lines after the first get the indentation of the template line */
} tpl_subst;

/* Load and check the scenario, the --set values, the run parameters and the lineup. Every
 * function below returns CFS_EXIT_OK, or an exit code with the reason in err: CFS_EXIT_USAGE
 * for bad input, CFS_EXIT_ERROR when the machine failed (a directory, a file). */
int rundir_configure(launch_run *r, const launch_options *o, char *err, size_t errlen);
/* Make the run directory and write the resolved scenario; choose the run id and tag. */
int rundir_create(launch_run *r, const launch_options *o, char *err, size_t errlen);
/* A local run's loopback-only Cyclone configuration, set as this process's CYCLONEDDS_URI. */
int rundir_write_loopback(launch_run *r, char *err, size_t errlen);
void rundir_free(launch_run *r);

/* Write qos/TEMPLATE with every key replaced by its value. 0, or -1 with err. */
int rundir_write_config(const char *data_dir, const char *template_name, const char *path,
                        const tpl_subst *subs, int n_subs, char *err, size_t errlen);
/* The executable of a lineup entry: its first word, a path if it holds '/', else a program
 * beside the launcher. */
void rundir_program_path(const cfs_lineup_entry *e, const char *bindir, char *out, size_t outlen);
/* Run in a private network namespace with only loopback, where the kernel allows it. */
void rundir_isolate_network(void);

#endif
