/* supervise: the launcher's children, started, watched and reaped (supervise.h). */
#define _GNU_SOURCE
#include "supervise.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cfs_time.h"

sup_child sup_children[SUP_MAX_CHILDREN];
int sup_n_children;
static int sigchld_pipe[2] = {-1, -1};

static void on_sigchld(int sig) {
  (void)sig;
  int saved = errno;
  if (write(sigchld_pipe[1], "c", 1) < 0) { /* full: a wake-up is pending anyway */
  }
  errno = saved;
}

int sup_init(void) {
  if (pipe2(sigchld_pipe, O_CLOEXEC | O_NONBLOCK) != 0) return -1;
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_sigchld;
  sa.sa_flags = SA_RESTART; /* no SA_NOCLDSTOP: a stop matters (a frozen participant) */
  if (sigaction(SIGCHLD, &sa, NULL) != 0) return -1;
  signal(SIGPIPE, SIG_IGN);
  return 0;
}

pid_t sup_spawn(const char *name, char *const argv[], const char *dds_uri, int capture_stderr,
                int keep_fd) {
  if (sup_n_children == SUP_MAX_CHILDREN) {
    errno = EMFILE;
    return -1;
  }
  int errp[2] = {-1, -1};
  if (capture_stderr && pipe2(errp, O_CLOEXEC) != 0) return -1;
  pid_t pid = fork();
  if (pid < 0) {
    if (errp[0] >= 0) close(errp[0]), close(errp[1]);
    return -1;
  }
  if (pid == 0) {
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    signal(SIGPIPE, SIG_DFL);
    signal(SIGCHLD, SIG_DFL);
    if (errp[1] >= 0 && dup2(errp[1], 2) < 0) _exit(127);
    if (keep_fd >= 0 && fcntl(keep_fd, F_SETFD, 0) != 0) _exit(127);
    if (dds_uri && setenv("CYCLONEDDS_URI", dds_uri, 1) != 0) _exit(127);
    execvp(argv[0], argv);
    fprintf(stderr, "cfsim run: cannot start %s (%s): %s\n", name, argv[0], strerror(errno));
    _exit(127);
  }
  sup_child *c = &sup_children[sup_n_children++];
  memset(c, 0, sizeof *c);
  c->pid = pid;
  snprintf(c->name, sizeof c->name, "%s", name);
  c->err_fd = errp[0];
  if (errp[1] >= 0) {
    close(errp[1]);
    fcntl(c->err_fd, F_SETFL, O_NONBLOCK);
  }
  return pid;
}

static sup_child *find_child(pid_t pid) {
  for (int i = 0; i < sup_n_children; i++)
    if (sup_children[i].pid == pid) return &sup_children[i];
  return NULL;
}

void sup_reap(void) {
  int status;
  pid_t pid;
  struct rusage ru;
  while ((pid = wait4(-1, &status, WNOHANG | WUNTRACED | WCONTINUED, &ru)) > 0) {
    sup_child *c = find_child(pid);
    if (!c) continue;
    if (WIFSTOPPED(status)) {
      if (c->stopped_since == 0) c->stopped_since = cfs_now_s();
      c->stop_signal = WSTOPSIG(status);
    } else if (WIFCONTINUED(status)) {
      c->stopped_since = 0;
    } else {
      c->exited = 1;
      c->status = status;
      c->usage = ru;
      c->stopped_since = 0;
    }
  }
}

int sup_running(void) {
  int n = 0;
  for (int i = 0; i < sup_n_children; i++)
    n += !sup_children[i].exited;
  return n;
}

void sup_signal_all(int sig) {
  for (int i = 0; i < sup_n_children; i++)
    if (!sup_children[i].exited) kill(sup_children[i].pid, sig);
}

/* Pass what a child wrote on stderr to ours, remembering its last line. 0 at EOF. */
static int forward(sup_child *c) {
  char buf[4096];
  for (;;) {
    ssize_t got = read(c->err_fd, buf, sizeof buf);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) return 1; /* EAGAIN: all read */
    if (got == 0) {
      if (c->line_len) {
        memcpy(c->last_line, c->line, c->line_len);
        c->last_line[c->line_len] = '\0';
        c->line_len = 0;
      }
      close(c->err_fd);
      c->err_fd = -1;
      return 0;
    }
    for (ssize_t off = 0; off < got;) {
      ssize_t w = write(2, buf + off, (size_t)(got - off));
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) break; /* our stderr is gone: keep reading, so the child never blocks */
      off += w;
    }
    for (ssize_t i = 0; i < got; i++) {
      char ch = buf[i];
      if (ch == '\n' || ch == '\r') {
        if (c->line_len) {
          memcpy(c->last_line, c->line, c->line_len);
          c->last_line[c->line_len] = '\0';
        }
        c->line_len = 0;
      } else if (c->line_len < sizeof c->line - 1) {
        c->line[c->line_len++] = ch;
      }
    }
  }
}

void sup_poll(double timeout_s) {
  struct pollfd pf[SUP_MAX_CHILDREN + 1];
  sup_child *of[SUP_MAX_CHILDREN + 1];
  int n = 0;
  pf[n].fd = sigchld_pipe[0];
  pf[n].events = POLLIN;
  of[n++] = NULL;
  for (int i = 0; i < sup_n_children; i++)
    if (sup_children[i].err_fd >= 0) {
      pf[n].fd = sup_children[i].err_fd;
      pf[n].events = POLLIN;
      of[n++] = &sup_children[i];
    }
  if (poll(pf, (nfds_t)n, (int)(timeout_s * 1000)) > 0) {
    char drain[64];
    if (pf[0].revents)
      while (read(sigchld_pipe[0], drain, sizeof drain) > 0) {
      }
    for (int k = 1; k < n; k++)
      if (pf[k].revents) forward(of[k]);
  }
  sup_reap();
}

void sup_wait_all(double timeout_s) {
  double deadline = cfs_now_s() + timeout_s;
  while (sup_running() && cfs_now_s() < deadline)
    sup_poll(0.01);
  if (!sup_running()) return;
  sup_signal_all(SIGTERM);
  deadline = cfs_now_s() + 1.0;
  while (sup_running() && cfs_now_s() < deadline)
    sup_poll(0.01);
  if (sup_running()) {
    sup_signal_all(SIGKILL);
    while (sup_running())
      sup_poll(0.005);
  }
}

static const char *signal_name(int sig, char *buf, size_t buflen) {
  const char *abbrev = sigabbrev_np(sig);
  snprintf(buf, buflen, "SIG%s", abbrev ? abbrev : "?");
  return buf;
}

void sup_describe(sup_child *c, char *out, size_t outlen) {
  if (c->err_fd >= 0) forward(c); /* what it wrote just before */
  char sig[32];
  int used;
  if (c->exited && WIFSIGNALED(c->status))
    used = snprintf(out, outlen, "was killed by signal %d (%s)", WTERMSIG(c->status),
                    signal_name(WTERMSIG(c->status), sig, sizeof sig));
  else if (c->exited)
    used = snprintf(out, outlen, "exited with status %d", WEXITSTATUS(c->status));
  else if (c->stopped_since > 0)
    used = snprintf(out, outlen,
                    "is unresponsive: stopped by signal %d (%s) %.2f s ago (frozen, not gone)",
                    c->stop_signal, signal_name(c->stop_signal, sig, sizeof sig),
                    cfs_now_s() - c->stopped_since);
  else
    used = snprintf(out, outlen, "is running");
  const char *last = c->line_len ? NULL : c->last_line;
  char partial[sizeof c->line];
  if (c->line_len) { /* a line without its newline yet */
    memcpy(partial, c->line, c->line_len);
    partial[c->line_len] = '\0';
    last = partial;
  }
  if (used > 0 && (size_t)used < outlen && last && last[0])
    snprintf(out + used, outlen - (size_t)used, "; its last line on stderr: %s", last);
}

/* The time-master died (a signal, not an exit): it cannot abort the run, so the launcher does. */
static int master_died(const sup_child *m) {
  return m->exited && WIFSIGNALED(m->status);
}

static void append(char *out, size_t outlen, const char *fmt, const char *name, pid_t pid) {
  size_t used = strlen(out);
  if (used < outlen) snprintf(out + used, outlen - used, fmt, used ? ", " : "", name, (int)pid);
}

void sup_supervise(const sup_plan *plan, sup_outcome *out) {
  memset(out, 0, sizeof *out);
  sup_child *master = &sup_children[0];
  double master_gone = 0;
  while (sup_running()) {
    if (plan->interrupted && *plan->interrupted) return;
    sup_poll(0.02);
    double now = cfs_now_s();
    if (!master->exited && !master->killed && master->stopped_since > 0 &&
        now - master->stopped_since >= SUP_STOPPED_S) {
      /* a frozen time-master aborts nothing: it is killed, and handled as dead below */
      char how[200];
      sup_describe(master, how, sizeof how);
      snprintf(out->master, sizeof out->master, "the time-master (pid %d) %s; killed",
               (int)master->pid, how);
      kill(master->pid, SIGKILL);
      master->killed = 1;
    }
    if (master->exited && master_gone == 0) {
      master_gone = now;
      if (master_died(master)) {
        char how[200];
        sup_describe(master, how, sizeof how);
        if (!out->master[0]) /* not frozen first */
          snprintf(out->master, sizeof out->master, "the time-master (pid %d) %s", (int)master->pid,
                   how);
        /* nobody aborts the run now: stop the participants (they cannot go on without it),
         * and say so at once, not after they are gone */
        for (int i = 1; i < sup_n_children; i++)
          if (!sup_children[i].exited) kill(sup_children[i].pid, SIGTERM);
        if (plan->master_died) plan->master_died(plan->arg, out->master);
      }
    }
    for (int i = 1; i < sup_n_children && !master->exited && plan->report_fd >= 0; i++) {
      sup_child *c = &sup_children[i];
      /* exit 3 is a participant following the Abort: not news to the time-master */
      int exited = c->exited && !(WIFEXITED(c->status) && WEXITSTATUS(c->status) == 3);
      int frozen = !c->exited && c->stopped_since > 0 && now - c->stopped_since >= SUP_STOPPED_S;
      if (c->reported || !(exited || frozen)) continue;
      char what[600], line[800];
      sup_describe(c, what, sizeof what);
      snprintf(line, sizeof line, "participant '%s' (pid %d) %s", c->name, (int)c->pid, what);
      for (char *p = line; *p; p++)
        if (*p == '\t' || *p == '\n') *p = ' ';
      dprintf(plan->report_fd, "%s\t%s\n", c->name, line); /* EPIPE: the master just went */
      c->reported = 1;
      if (!out->fault[0]) snprintf(out->fault, sizeof out->fault, "%s", line);
    }
    if (master_gone > 0) {
      int completed = WIFEXITED(master->status) && WEXITSTATUS(master->status) == 0;
      double grace = completed ? plan->completed_grace_s : SUP_ABORT_GRACE_S;
      for (int i = 1; i < sup_n_children; i++) {
        sup_child *c = &sup_children[i];
        /* a frozen one cannot exit by itself: no grace for it */
        if (c->exited || c->killed || (now - master_gone <= grace && c->stopped_since == 0))
          continue;
        kill(c->pid, SIGKILL);
        c->killed = 1;
        append(out->killed, sizeof out->killed, "%s'%s' (pid %d)", c->name, c->pid);
      }
    }
  }
  /* everything they wrote before exiting */
  for (int i = 0; i < sup_n_children; i++)
    while (sup_children[i].err_fd >= 0 && forward(&sup_children[i]))
      if (poll(&(struct pollfd){sup_children[i].err_fd, POLLIN, 0}, 1, 100) <= 0) break;
}

int sup_exit_code(const sup_child *c) {
  if (WIFEXITED(c->status)) return WEXITSTATUS(c->status);
  return 128 + WTERMSIG(c->status);
}

void sup_write_processes(const char *path) {
  FILE *f = fopen(path, "w");
  if (!f) return;
  fprintf(f, "[\n");
  for (int i = 0; i < sup_n_children; i++) {
    const sup_child *c = &sup_children[i];
    double user = c->usage.ru_utime.tv_sec + 1e-6 * c->usage.ru_utime.tv_usec;
    double sys = c->usage.ru_stime.tv_sec + 1e-6 * c->usage.ru_stime.tv_usec;
    fprintf(f,
            "  {\"name\": \"%s\", \"pid\": %d, \"exit\": %d, \"max_rss_kb\": %ld, "
            "\"user_s\": %.6f, \"sys_s\": %.6f}%s\n",
            c->name, c->pid, sup_exit_code(c), c->usage.ru_maxrss, user, sys,
            i + 1 < sup_n_children ? "," : "");
  }
  fprintf(f, "]\n");
  fclose(f);
}

int sup_run_to_end(char *const argv[]) {
  pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    execvp(argv[0], argv);
    _exit(127);
  }
  int status;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : -1;
}
