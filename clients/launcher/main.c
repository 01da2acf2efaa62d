/* cfsim-launch: `./cfsim run`. Resolves a scenario, writes the run directory (resolved scenario,
 * a loopback-only Cyclone configuration with a discovery tag unique to the run), spawns the
 * time-master and every participant, supervises them and reaps every child on exit, failure
 * or Ctrl-C. The exit status is the run's: 0 completed, non-zero with a one-line reason. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <net/if.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cfs_build.h"
#include "cfs_fused.h"
#include "cfs_services.h"
#include "cfs_registry.h"
#include "cfs_run.h"
#include "cfs_scenario.h"
#include "cfs_time.h"

#define ME "cfsim run"

typedef struct {
  pid_t pid;
  char name[64];
  int status; /* valid once exited */
  int exited;
  struct rusage usage; /* peak RSS and CPU time, once exited */
} child;

static child children[CFS_MAX_LINEUP + 1];
static int n_children;
static volatile sig_atomic_t got_signal;

static void on_signal(int sig) { got_signal = sig; }

static int mkdirs(const char *path) {
  char tmp[1024];
  snprintf(tmp, sizeof tmp, "%s", path);
  for (char *p = tmp + 1; *p; p++) {
    if (*p != '/') continue;
    *p = '\0';
    if (mkdir(tmp, 0755) != 0 && errno != EEXIST) return -1;
    *p = '/';
  }
  return mkdir(tmp, 0755) != 0 && errno != EEXIST ? -1 : 0;
}

static int write_cyclone_config(const char *path, const char *tag, char *err, size_t errlen) {
  char tpl_path[1024];
  snprintf(tpl_path, sizeof tpl_path, "%s/qos/loopback.xml.in", CFS_SOURCE_DIR);
  FILE *in = fopen(tpl_path, "r");
  if (!in) {
    snprintf(err, errlen, "cannot read %s", tpl_path);
    return -1;
  }
  FILE *out = fopen(path, "w");
  if (!out) {
    fclose(in);
    snprintf(err, errlen, "cannot write %s", path);
    return -1;
  }
  char line[1024];
  while (fgets(line, sizeof line, in)) {
    char *at = strstr(line, "@TAG@");
    if (at) {
      *at = '\0';
      fprintf(out, "%s%s%s", line, tag, at + 5);
    } else {
      fputs(line, out);
    }
  }
  fclose(in);
  return fclose(out) == 0 ? 0 : -1;
}

/* Run in a private network namespace with only loopback, where the kernel allows it. */
static void isolate_network(void) {
  if (unshare(CLONE_NEWNET) != 0) {
    fprintf(stderr, ME ": note: no private network namespace (%s); loopback configuration only\n",
            strerror(errno));
    return;
  }
  int fd = socket(AF_INET, SOCK_DGRAM, 0);
  struct ifreq ifr;
  memset(&ifr, 0, sizeof ifr);
  snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "lo");
  if (fd < 0 || ioctl(fd, SIOCGIFFLAGS, &ifr) != 0 ||
      (ifr.ifr_flags |= IFF_UP, ioctl(fd, SIOCSIFFLAGS, &ifr)) != 0)
    fprintf(stderr, ME ": note: cannot bring up lo in the private namespace\n");
  if (fd >= 0) close(fd);
}

static pid_t spawn(const char *name, char *const argv[]) {
  pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    execv(argv[0], argv);
    fprintf(stderr, ME ": cannot start %s (%s): %s\n", name, argv[0], strerror(errno));
    _exit(127);
  }
  child *c = &children[n_children++];
  c->pid = pid;
  snprintf(c->name, sizeof c->name, "%s", name);
  c->exited = 0;
  return pid;
}

static int reap(void) {
  int any = 0, status;
  pid_t pid;
  struct rusage ru;
  while ((pid = wait4(-1, &status, WNOHANG, &ru)) > 0) {
    for (int i = 0; i < n_children; i++) {
      if (children[i].pid == pid) {
        children[i].exited = 1;
        children[i].status = status;
        children[i].usage = ru;
        any = 1;
      }
    }
  }
  return any;
}

static int running(void) {
  int n = 0;
  for (int i = 0; i < n_children; i++) n += !children[i].exited;
  return n;
}

static void signal_all(int sig) {
  for (int i = 0; i < n_children; i++)
    if (!children[i].exited) kill(children[i].pid, sig);
}

/* Wait up to timeout_s for every child to exit; then terminate, then kill, the rest. */
static void wait_all(double timeout_s) {
  double deadline = cfs_now_s() + timeout_s;
  while (running() && cfs_now_s() < deadline) {
    reap();
    if (running()) usleep(10000);
  }
  if (!running()) return;
  signal_all(SIGTERM);
  deadline = cfs_now_s() + 1.0;
  while (running() && cfs_now_s() < deadline) {
    reap();
    if (running()) usleep(10000);
  }
  if (running()) {
    signal_all(SIGKILL);
    while (running()) {
      reap();
      usleep(5000);
    }
  }
}

static int exit_code(const child *c) {
  if (WIFEXITED(c->status)) return WEXITSTATUS(c->status);
  return 128 + WTERMSIG(c->status);
}

/* Programs live beside the launcher (build/bin, or wherever they were installed). */
static void bin_dir(char *out, size_t outlen) {
  ssize_t n = readlink("/proc/self/exe", out, outlen - 1);
  if (n <= 0) {
    snprintf(out, outlen, "%s", CFS_BIN_DIR);
    return;
  }
  out[n] = '\0';
  char *slash = strrchr(out, '/');
  if (slash) *slash = '\0';
}

/* --fused: every participant in this process, no DDS; same tick order, same log. */
static int run_fused(const cfs_scenario *sc, const cfs_run_params *run, const cfs_lineup *lineup,
                     const char *logp, const char *summary, const char *run_id) {
  cfs_participant parts[CFS_MAX_LINEUP];
  int n = 0, rc = CFS_EXIT_USAGE;
  char err[1024];
  memset(parts, 0, sizeof parts);
  for (int i = 0; i < lineup->n; i++) {
    const cfs_lineup_entry *e = &lineup->e[i];
    if (strcmp(e->role, "recorder") == 0) continue;
    const cfs_service *svc = cfs_service_find(e->role);
    if (!svc || strcmp(e->program + 6, e->role) != 0) {
      fprintf(stderr, ME ": --fused: participant '%s' (%s) has no in-process implementation; "
              "run it distributed\n", e->name, e->program);
      goto out;
    }
    cfs_participant *p = &parts[n++];
    snprintf(p->name, sizeof p->name, "%s", e->name);
    snprintf(p->role, sizeof p->role, "%s", e->role);
    if (svc->create(p, sc, run, err, sizeof err) != 0) {
      fprintf(stderr, ME ": %s: %s\n", e->name, err);
      goto out;
    }
  }
  cfs_fused_result res = {0};
  rc = cfs_exec_fused(parts, n, sc, run, lineup, run->record ? logp : NULL, &res, err,
                      sizeof err) == 0
           ? CFS_EXIT_OK
           : CFS_EXIT_ERROR;
  if (rc != CFS_EXIT_OK) fprintf(stderr, ME ": --fused: %s\n", err);
  cfs_summary s = {sc->name, run_id, "fused", run->seed, res.base_rate_hz, res.end_tick,
                   rc == CFS_EXIT_OK ? res.end_tick : 0, res.wall_s, n, 0,
                   rc == CFS_EXIT_OK ? "completed" : "aborted", rc == CFS_EXIT_OK ? "completed" : err};
  if (cfs_summary_write(summary, &s) != 0) fprintf(stderr, ME ": cannot write %s\n", summary);
out:
  for (int i = 0; i < n; i++) cfs_participant_destroy(&parts[i]);
  return rc;
}

/* processes.json: what each process cost (for ./cfsim bench and the curious). */
static void write_processes(const char *path) {
  FILE *f = fopen(path, "w");
  if (!f) return;
  fprintf(f, "[\n");
  for (int i = 0; i < n_children; i++) {
    const child *c = &children[i];
    double user = c->usage.ru_utime.tv_sec + 1e-6 * c->usage.ru_utime.tv_usec;
    double sys = c->usage.ru_stime.tv_sec + 1e-6 * c->usage.ru_stime.tv_usec;
    fprintf(f, "  {\"name\": \"%s\", \"pid\": %d, \"exit\": %d, \"max_rss_kb\": %ld, "
            "\"user_s\": %.6f, \"sys_s\": %.6f}%s\n", c->name, c->pid, exit_code(c),
            c->usage.ru_maxrss, user, sys, i + 1 < n_children ? "," : "");
  }
  fprintf(f, "]\n");
  fclose(f);
}

static void usage(void) {
  fprintf(stderr,
          "usage: ./cfsim run NAME|FILE [--out DIR] [--set key=value]... [--window N]\n"
          "                   [--realtime F] [--isolate] [--fused]\n"
          "  NAME is a built-in scenario (e.g. paper/line), FILE a scenario YAML file.\n"
          "  --out DIR      run directory (default out/<scenario>): run.cbor, summary.json\n"
          "  --set k=v      override a parameter (e.g. physics.mass=0.03303)\n"
          "  --window N     lockstep window in periods of the fastest participant (1 = strict)\n"
          "  --realtime F   pace to wall clock x F (0: as fast as possible)\n"
          "  --isolate      run inside a private network namespace (loopback only)\n"
          "  --fused        every participant in this process, no DDS (same results)\n");
}

int main(int argc, char **argv) {
  const char *out_dir = NULL;
  char *sets[80];
  int n_sets = 0, isolate = 0, fused = 0;
  char window_set[64], realtime_set[64];
  static const struct option opts[] = {
      {"out", required_argument, 0, 'o'},      {"set", required_argument, 0, 's'},
      {"window", required_argument, 0, 'w'},   {"realtime", required_argument, 0, 'r'},
      {"isolate", no_argument, 0, 'i'},        {"fused", no_argument, 0, 'f'},
      {"help", no_argument, 0, 'h'},
      {0, 0, 0, 0}};
  int c;
  while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
    if ((c == 's' || c == 'w' || c == 'r') && n_sets >= 78) {
      fprintf(stderr, ME ": too many --set options\n");
      return CFS_EXIT_USAGE;
    }
    switch (c) {
    case 'o': out_dir = optarg; break;
    case 's': sets[n_sets++] = optarg; break;
    case 'w':
      snprintf(window_set, sizeof window_set, "run.window=%s", optarg);
      sets[n_sets++] = window_set;
      break;
    case 'r':
      snprintf(realtime_set, sizeof realtime_set, "run.realtime=%s", optarg);
      sets[n_sets++] = realtime_set;
      break;
    case 'i': isolate = 1; break;
    case 'f': fused = 1; break;
    case 'h': usage(); return 0;
    default: usage(); return CFS_EXIT_USAGE;
    }
  }
  if (optind != argc - 1) {
    usage();
    return CFS_EXIT_USAGE;
  }
  const char *scenario = argv[optind];
  char err[1024];
  cfs_scenario sc;
  cfs_run_params run;
  cfs_lineup lineup;
  if (cfs_scenario_load(&sc, scenario, err, sizeof err) != 0) goto bad_nofree;
  for (int i = 0; i < n_sets; i++)
    if (cfs_scenario_set(&sc, sets[i], err, sizeof err) != 0) goto bad;
  if (cfs_registry_check(&sc, err, sizeof err) != 0 ||
      cfs_run_params_load(&sc, &run, err, sizeof err) != 0 ||
      cfs_lineup_build(&sc, &run, &lineup, err, sizeof err) != 0)
    goto bad;

  char dir[512], path[700], cfg[700], scn[700], summary[700], logp[700];
  if (out_dir) {
    snprintf(dir, sizeof dir, "%s", out_dir);
  } else {
    char flat[64];
    snprintf(flat, sizeof flat, "%s", sc.name);
    for (char *p = flat; *p; p++)
      if (*p == '/') *p = '-';
    snprintf(dir, sizeof dir, "out/%s", flat);
  }
  if (mkdirs(dir) != 0) {
    snprintf(err, sizeof err, "cannot create run directory %s: %s", dir, strerror(errno));
    goto bad;
  }
  snprintf(scn, sizeof scn, "%s/scenario.yaml", dir);
  snprintf(summary, sizeof summary, "%s/summary.json", dir);
  snprintf(logp, sizeof logp, "%s/run.cbor", dir);
  snprintf(cfg, sizeof cfg, "%s/cyclonedds.xml", dir);
  unlink(summary);
  if (cfs_scenario_write(&sc, scn, err, sizeof err) != 0) goto bad;

  /* a discovery tag no other run on this machine can share */
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  unsigned rnd = 0;
  int ufd = open("/dev/urandom", O_RDONLY);
  if (ufd >= 0) {
    if (read(ufd, &rnd, sizeof rnd) != (ssize_t)sizeof rnd) rnd = 0;
    close(ufd);
  }
  char run_id[64];
  snprintf(run_id, sizeof run_id, "%lx-%x-%08x", (long)ts.tv_sec, (unsigned)getpid(), rnd);
  char tag[80];
  snprintf(tag, sizeof tag, "cfsim-%s", run_id);
  if (fused) {
    int frc = run_fused(&sc, &run, &lineup, logp, summary, run_id);
    cfs_scenario_free(&sc);
    return frc;
  }
  if (write_cyclone_config(cfg, tag, err, sizeof err) != 0) goto bad;
  snprintf(path, sizeof path, "file://%s", cfg);
  if (cfg[0] != '/') {
    char cwd[512];
    if (getcwd(cwd, sizeof cwd)) snprintf(path, sizeof path, "file://%s/%s", cwd, cfg);
  }
  setenv("CYCLONEDDS_URI", path, 1);
  if (isolate) isolate_network();

  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGHUP, &sa, NULL);

  char bindir[512], master_bin[600];
  bin_dir(bindir, sizeof bindir);
  snprintf(master_bin, sizeof master_bin, "%s/cfsim-timemaster", bindir);
  char *margv[] = {master_bin, "--scenario", scn, "--run-id", run_id, "--summary", summary,
                   isatty(2) ? "--progress" : NULL, NULL};
  if (spawn("timemaster", margv) < 0) {
    snprintf(err, sizeof err, "fork failed: %s", strerror(errno));
    goto bad;
  }
  for (int i = 0; i < lineup.n; i++) {
    const cfs_lineup_entry *e = &lineup.e[i];
    /* a client spec may carry arguments: "name:program --flag value" */
    char prog[sizeof e->program], bin[700];
    snprintf(prog, sizeof prog, "%s", e->program);
    char *extra[16];
    int n_extra = 0;
    char *save = NULL, *word = strtok_r(prog, " ", &save);
    if (strchr(word, '/')) snprintf(bin, sizeof bin, "%s", word);
    else snprintf(bin, sizeof bin, "%s/%s", bindir, word);
    while ((word = strtok_r(NULL, " ", &save)) != NULL && n_extra < 16) extra[n_extra++] = word;
    char *pargv[32] = {bin, "--scenario", scn, "--name", (char *)e->name};
    int k = 5;
    if (strcmp(e->role, "recorder") == 0) {
      pargv[k++] = "--log";
      pargv[k++] = logp;
    }
    for (int j = 0; j < n_extra; j++) pargv[k++] = extra[j];
    pargv[k] = NULL;
    if (spawn(e->name, pargv) < 0) {
      snprintf(err, sizeof err, "fork failed: %s", strerror(errno));
      signal_all(SIGKILL);
      wait_all(1.0);
      goto bad;
    }
  }

  /* who is who, for users and tests that need a PID (never kill by name) */
  char pids_path[700];
  snprintf(pids_path, sizeof pids_path, "%s/pids", dir);
  FILE *pf = fopen(pids_path, "w");
  if (pf) {
    for (int i = 0; i < n_children; i++) fprintf(pf, "%s %d\n", children[i].name, children[i].pid);
    fclose(pf);
  }

  /* supervise: the master decides the outcome; the others follow its Stop or Abort */
  const child *master = &children[0];
  double master_gone = 0;
  double grace = run.stall_timeout_s + 5.0;
  while (running()) {
    if (got_signal) {
      fprintf(stderr, "\n" ME ": interrupted, stopping %d processes\n", running());
      signal_all(SIGTERM);
      wait_all(2.0);
      cfs_scenario_free(&sc);
      return 128 + got_signal;
    }
    reap();
    if (master->exited && master_gone == 0) master_gone = cfs_now_s();
    if (master_gone > 0 && cfs_now_s() - master_gone > grace) {
      fprintf(stderr, ME ": participants still running %.0f s after the time-master; killing\n",
              grace);
      wait_all(0);
    }
    usleep(20000);
  }
  char procs_path[700];
  snprintf(procs_path, sizeof procs_path, "%s/processes.json", dir);
  write_processes(procs_path);
  int rc = exit_code(master);
  const char *failed = NULL;
  int failed_rc = 0;
  for (int i = 1; i < n_children; i++)
    if (exit_code(&children[i]) != 0 && !failed) {
      failed = children[i].name;
      failed_rc = exit_code(&children[i]);
    }
  if (rc == 0 && failed) {
    fprintf(stderr, ME ": participant '%s' failed (exit %d) after the run completed\n", failed,
            failed_rc);
    rc = CFS_EXIT_ERROR;
  } else if (rc != 0) {
    fprintf(stderr, ME ": '%s' failed (time-master exit %d); run directory %s\n", sc.name, rc,
            dir);
  }
  cfs_scenario_free(&sc);
  return rc;
bad:
  cfs_scenario_free(&sc);
bad_nofree:
  fprintf(stderr, ME ": %s\n", err);
  return CFS_EXIT_USAGE;
}
