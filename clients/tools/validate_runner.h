/* validate_runner: runs a list of child programs, at most N at a time, each with its output in a
 * log file, and reports how each ended. Used by cfsim-validate and cfsim-compare-profiles to run
 * cfsim-launch, with the run directories and output files both make.
 *
 * SIGINT, SIGTERM and SIGHUP during validate_runner_run are forwarded (as SIGTERM) to the
 * children still running, which are then waited for; the jobs not started yet stay unstarted. */
#ifndef VALIDATE_RUNNER_H
#define VALIDATE_RUNNER_H

#include <stddef.h>
#include <stdio.h>
#include <sys/types.h>

#define VALIDATE_RUNNER_MAX_ARGS 16
#define VALIDATE_RUNNER_REASON_LEN 512

typedef enum {
  VALIDATE_JOB_PENDING,
  VALIDATE_JOB_RUNNING,
  VALIDATE_JOB_OK,    /* exit status 0 */
  VALIDATE_JOB_FAILED /* could not start, non-zero exit, or killed */
} validate_job_state;

typedef struct {
  /* set by the caller */
  const char *name;                               /* for messages */
  const char *argv[VALIDATE_RUNNER_MAX_ARGS + 1]; /* program path first, NULL-terminated */
  const char *log_path;                           /* the child's stdout and stderr (truncated) */
  /* set by the runner */
  validate_job_state state;
  pid_t pid;
  int exit_code;                           /* exit status, or 128 + signal number */
  double start_s, wall_s;                  /* monotonic start time and duration, s */
  char reason[VALIDATE_RUNNER_REASON_LEN]; /* why it failed: exit code and the log's last line */
} validate_job;

/* Called in the parent each time a job has ended (ok or failed). */
typedef void (*validate_runner_done_fn)(const validate_job *job, void *context);
/* A done function that prints "PROGRAM: done NAME 1.2 s" or "... FAILED ... reason" to stderr;
 * context is the program's name (const char *). */
void validate_runner_report(const validate_job *job, void *context);

/* Runs the jobs in array order, at most max_parallel at once. Returns 0 when every job ran (each
 * job's state says how it ended), or -1 when a signal stopped the run early (interrupted gets
 * the signal number). */
int validate_runner_run(validate_job *jobs, size_t n_jobs, int max_parallel,
                        validate_runner_done_fn on_done, void *context, int *interrupted);

/* Monotonic clock, s. */
double validate_runner_now_s(void);

/* mkdir -p. Returns 0, or -1 with errno set. */
int validate_runner_mkdirs(const char *path);

/* A run's directory <out_dir>/runs/<name>, made with its parents and without an earlier run's
 * run.cbor (a failed run must not leave that to be read as its own), and its launch log
 * <dir>/launch.log. Returns 0, or -1 after a message "<me>: ..." on stderr. */
int validate_runner_run_dir(const char *me, const char *out_dir, const char *name, char *dir,
                            size_t dir_size, char *log, size_t log_size);

/* path opened for writing, or NULL after "<me>: cannot write <path>: <reason>" on stderr. */
FILE *validate_runner_create(const char *me, const char *path);
/* Closes f, written to path: 0, or -1 after "<me>: error writing <path>" on stderr when a write
 * or the close failed. */
int validate_runner_close(const char *me, FILE *f, const char *path);

/* The executable `program` in this executable's own directory (cfsim-launch beside
 * cfsim-validate). Returns 0 when it exists and is executable, else -1. */
int validate_runner_sibling(const char *program, char *path, size_t size);

#endif
