#include "validate_runner.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* The one piece of process-wide state: which signal asked us to stop (signal handlers can
 * reach nothing else). */
static volatile sig_atomic_t stop_signal;

static void on_stop_signal(int sig) {
  stop_signal = sig;
}

double validate_runner_now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The last non-empty line of a log file, for a failure message. */
static void last_log_line(const char *path, char *out, size_t size) {
  out[0] = '\0';
  FILE *f = fopen(path, "r");
  if (f == NULL) return;
  char line[VALIDATE_RUNNER_REASON_LEN];
  while (fgets(line, sizeof line, f) != NULL) {
    line[strcspn(line, "\r\n")] = '\0';
    if (line[0] != '\0') snprintf(out, size, "%s", line);
  }
  fclose(f);
}

static void set_failed(validate_job *job, const char *what) {
  char last[VALIDATE_RUNNER_REASON_LEN];
  last_log_line(job->log_path, last, sizeof last);
  job->state = VALIDATE_JOB_FAILED;
  if (last[0] != '\0')
    snprintf(job->reason, sizeof job->reason, "%s: %s (log %s)", what, last, job->log_path);
  else
    snprintf(job->reason, sizeof job->reason, "%s (log %s is empty)", what, job->log_path);
}

static int start_job(validate_job *job) {
  job->start_s = validate_runner_now_s();
  int log_fd = open(job->log_path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) {
    job->state = VALIDATE_JOB_FAILED;
    snprintf(job->reason, sizeof job->reason, "cannot create %s: %s", job->log_path,
             strerror(errno));
    return -1;
  }
  pid_t pid = fork();
  if (pid < 0) {
    close(log_fd);
    job->state = VALIDATE_JOB_FAILED;
    snprintf(job->reason, sizeof job->reason, "fork failed: %s", strerror(errno));
    return -1;
  }
  if (pid == 0) {
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    signal(SIGHUP, SIG_DFL);
    int null_fd = open("/dev/null", O_RDONLY);
    if (null_fd < 0 || dup2(null_fd, STDIN_FILENO) < 0 || dup2(log_fd, STDOUT_FILENO) < 0 ||
        dup2(log_fd, STDERR_FILENO) < 0)
      _exit(127);
    execv(job->argv[0], (char *const *)job->argv);
    fprintf(stderr, "cannot start %s: %s\n", job->argv[0], strerror(errno));
    _exit(127);
  }
  close(log_fd);
  job->pid = pid;
  job->state = VALIDATE_JOB_RUNNING;
  return 0;
}

static void finish_job(validate_job *job, int status) {
  job->wall_s = validate_runner_now_s() - job->start_s;
  if (WIFEXITED(status)) {
    job->exit_code = WEXITSTATUS(status);
    if (job->exit_code == 0) {
      job->state = VALIDATE_JOB_OK;
      job->reason[0] = '\0';
      return;
    }
    char what[64];
    snprintf(what, sizeof what, "exit %d", job->exit_code);
    set_failed(job, what);
  } else {
    job->exit_code = 128 + WTERMSIG(status);
    char what[64];
    snprintf(what, sizeof what, "killed by signal %d", WTERMSIG(status));
    set_failed(job, what);
  }
}

static validate_job *job_of_pid(validate_job *jobs, size_t n_jobs, pid_t pid) {
  for (size_t i = 0; i < n_jobs; i++)
    if (jobs[i].state == VALIDATE_JOB_RUNNING && jobs[i].pid == pid) return &jobs[i];
  return NULL;
}

int validate_runner_run(validate_job *jobs, size_t n_jobs, int max_parallel,
                        validate_runner_done_fn on_done, void *context, int *interrupted) {
  if (max_parallel < 1) max_parallel = 1;
  *interrupted = 0;
  stop_signal = 0;
  struct sigaction sa, old[3];
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  const int stop_signals[3] = {SIGINT, SIGTERM, SIGHUP};
  for (int s = 0; s < 3; s++)
    sigaction(stop_signals[s], &sa, &old[s]);

  for (size_t i = 0; i < n_jobs; i++) {
    jobs[i].state = VALIDATE_JOB_PENDING;
    jobs[i].pid = -1;
    jobs[i].exit_code = -1;
    jobs[i].wall_s = 0.0;
    jobs[i].reason[0] = '\0';
  }
  size_t next = 0;
  int running = 0;
  while (next < n_jobs || running > 0) {
    while (!stop_signal && next < n_jobs && running < max_parallel) {
      validate_job *job = &jobs[next++];
      if (start_job(job) == 0)
        running++;
      else if (on_done)
        on_done(job, context);
    }
    if (stop_signal) break;
    if (running == 0) continue;
    /* poll rather than block, so a stop signal is seen within one period whenever it comes */
    int status;
    pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid == 0 || (pid < 0 && errno == EINTR)) {
      const struct timespec period = {0, 20 * 1000 * 1000};
      nanosleep(&period, NULL);
      continue;
    }
    if (pid < 0) break; /* ECHILD: nothing left to wait for */
    validate_job *job = job_of_pid(jobs, n_jobs, pid);
    if (job == NULL) continue;
    running--;
    finish_job(job, status);
    if (on_done) on_done(job, context);
  }

  int result = 0;
  if (stop_signal) {
    *interrupted = stop_signal;
    result = -1;
    /* each launcher stops its own participants on SIGTERM */
    for (size_t i = 0; i < n_jobs; i++)
      if (jobs[i].state == VALIDATE_JOB_RUNNING) kill(jobs[i].pid, SIGTERM);
    while (running > 0) {
      int status;
      pid_t pid = waitpid(-1, &status, 0);
      if (pid < 0) {
        if (errno == EINTR) continue;
        break;
      }
      validate_job *job = job_of_pid(jobs, n_jobs, pid);
      if (job == NULL) continue;
      running--;
      finish_job(job, status);
    }
  }
  for (int s = 0; s < 3; s++)
    sigaction(stop_signals[s], &old[s], NULL);
  return result;
}

int validate_runner_mkdirs(const char *path) {
  char tmp[PATH_MAX];
  if (snprintf(tmp, sizeof tmp, "%s", path) >= (int)sizeof tmp) {
    errno = ENAMETOOLONG;
    return -1;
  }
  for (char *p = tmp + 1; *p; p++) {
    if (*p != '/') continue;
    *p = '\0';
    if (mkdir(tmp, 0755) != 0 && errno != EEXIST) return -1;
    *p = '/';
  }
  return mkdir(tmp, 0755) != 0 && errno != EEXIST ? -1 : 0;
}

int validate_runner_run_dir(const char *me, const char *out_dir, const char *name, char *dir,
                            size_t dir_size, char *log, size_t log_size) {
  if (snprintf(dir, dir_size, "%s/runs/%s", out_dir, name) >= (int)dir_size ||
      snprintf(log, log_size, "%s/launch.log", dir) >= (int)log_size) {
    fprintf(stderr, "%s: output path too long: %s\n", me, out_dir);
    return -1;
  }
  if (validate_runner_mkdirs(dir) != 0) {
    fprintf(stderr, "%s: cannot create %s: %s\n", me, dir, strerror(errno));
    return -1;
  }
  char old_log[PATH_MAX + 16];
  snprintf(old_log, sizeof old_log, "%s/run.cbor", dir);
  if (unlink(old_log) != 0 && errno != ENOENT) {
    fprintf(stderr, "%s: cannot remove %s: %s\n", me, old_log, strerror(errno));
    return -1;
  }
  return 0;
}

FILE *validate_runner_create(const char *me, const char *path) {
  FILE *f = fopen(path, "w");
  if (f == NULL) fprintf(stderr, "%s: cannot write %s: %s\n", me, path, strerror(errno));
  return f;
}

int validate_runner_close(const char *me, FILE *f, const char *path) {
  const int failed = ferror(f);
  if (fclose(f) != 0 || failed) {
    fprintf(stderr, "%s: error writing %s\n", me, path);
    return -1;
  }
  return 0;
}

int validate_runner_sibling(const char *program, char *path, size_t size) {
  char self[PATH_MAX];
  ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) return -1;
  self[n] = '\0';
  char *slash = strrchr(self, '/');
  if (slash == NULL) return -1;
  *slash = '\0';
  if (snprintf(path, size, "%s/%s", self, program) >= (int)size) return -1;
  return access(path, X_OK);
}

void validate_runner_report(const validate_job *job, void *context) {
  const char *program = context;
  if (job->state == VALIDATE_JOB_OK)
    fprintf(stderr, "%s: done    %-24s %7.1f s\n", program, job->name, job->wall_s);
  else
    fprintf(stderr, "%s: FAILED  %-24s %7.1f s  %s\n", program, job->name, job->wall_s,
            job->reason);
}
