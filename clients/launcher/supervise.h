/* supervise: the launcher's children, started, watched and reaped.
 *
 * The launcher is the parent of every local process of a run, so it learns at once (SIGCHLD,
 * waitpid) when one exits, is killed or is stopped, and it reads each participant's stderr
 * (forwarded to its own), so it can say what the process said last. A participant that exits
 * or stays stopped while the run goes on is reported to the time-master (--supervisor-fd),
 * which aborts the run naming it; the time-master does not judge those participants'
 * liveliness. After the time-master's exit, the others get a grace (SUP_ABORT_GRACE_S after an
 * abort), then SIGKILL by PID. */
#ifndef CFS_SUPERVISE_H
#define CFS_SUPERVISE_H

#include <signal.h>
#include <stddef.h>
#include <sys/resource.h>
#include <sys/types.h>

#define SUP_MAX_CHILDREN 80
/* Stopped (SIGSTOP, SIGTSTP) this long: unresponsive. Short stops (a job-control hiccup) are
 * not reported. */
#define SUP_STOPPED_S 0.25
/* After an aborted run's time-master exits, the others have this long to exit by themselves
 * (they exit on the Abort within milliseconds), then they are killed (SIGKILL by PID). */
#define SUP_ABORT_GRACE_S 0.5

typedef struct {
  pid_t pid;
  char name[64];
  int status; /* valid once exited */
  int exited;
  struct rusage usage; /* peak RSS and CPU time, once exited */
  int err_fd;          /* read end of its stderr (-1: not captured, or closed) */
  char line[512];      /* the stderr line being received */
  size_t line_len;
  char last_line[512];  /* the last non-empty line it wrote on stderr */
  double stopped_since; /* wall time it was seen stopped (0: running) */
  int stop_signal;
  int reported; /* its exit or freeze went to the time-master */
  int killed;   /* killed by the launcher after the grace */
} sup_child;

extern sup_child sup_children[SUP_MAX_CHILDREN];
extern int sup_n_children;

/* Once, before the first spawn: SIGCHLD wakes sup_poll; SIGPIPE is ignored (a report to a
 * time-master that just died must not kill the launcher). 0, or -1 with errno. */
int sup_init(void);
/* fork+exec argv[0] (a path, or found on PATH). dds_uri: the child's CYCLONEDDS_URI (NULL keeps
 * the launcher's); capture_stderr: the child's stderr comes through the launcher; keep_fd >= 0
 * stays open in the child (the time-master's report pipe). */
pid_t sup_spawn(const char *name, char *const argv[], const char *dds_uri, int capture_stderr,
                int keep_fd);
/* Take every state change of the children (exit, stop, continue) without blocking. */
void sup_reap(void);
int sup_running(void);
void sup_signal_all(int sig);
/* Wait up to timeout_s for every child to exit; then terminate, then kill, the rest. */
void sup_wait_all(double timeout_s);
/* Wait up to timeout_s for a child's state change or stderr output; forward the output, reap. */
void sup_poll(double timeout_s);
/* What happened to a child, for a one-line reason: "was killed by signal 9 (SIGKILL); its last
 * line on stderr: ..." (exited, or stopped). */
void sup_describe(sup_child *c, char *out, size_t outlen);

typedef struct {
  int report_fd;                            /* to the time-master (-1: nobody to report to) */
  double completed_grace_s;                 /* after the time-master completed the run */
  const volatile sig_atomic_t *interrupted; /* returns early when set */
  /* called once, at once, when the time-master died or was killed frozen (how: the reason) */
  void (*master_died)(void *arg, const char *how);
  void *arg;
} sup_plan;

typedef struct {
  char fault[700];  /* the first fault the launcher reported (participant and what) */
  char master[300]; /* the time-master died (not a normal exit): how */
  char killed[600]; /* killed after the grace: names and PIDs */
} sup_outcome;

/* Supervise until every child has exited (or *plan->interrupted). Child 0 is the time-master. */
void sup_supervise(const sup_plan *plan, sup_outcome *out);

/* A child's exit status as a shell reports it (128 + signal when killed). */
int sup_exit_code(const sup_child *c);
/* processes.json: name, pid, exit, peak RSS and CPU time of every child (./cfsim bench). */
void sup_write_processes(const char *path);
/* Run a command to its end, not supervised (ssh set-up, the security script); 0 if it exited
 * 0. */
int sup_run_to_end(char *const argv[]);

#endif
