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
#include "cfs_types.h"
#include "cfs_version.h"
#include "supervise.h"

#define ME "cfsim run"

#define child sup_child
#define children sup_children
#define n_children sup_n_children

static volatile sig_atomic_t got_signal;

static void on_signal(int sig) {
  got_signal = sig;
}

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

/* One text substitution of a configuration template. */
typedef struct {
  const char *key;   /* e.g. "@TAG@" */
  const char *value; /* lines after the first get the indentation of the template line */
} tpl_subst;

static void put_value(FILE *out, const char *value, const char *indent, size_t indent_len) {
  for (const char *v = value; *v; v++) {
    fputc(*v, out);
    if (*v == '\n' && v[1]) fwrite(indent, 1, indent_len, out);
  }
}

/* Write the Cyclone configuration qos/TEMPLATE with every key replaced by its value. One
 * function for every template (loopback, LAN), so they are filled the same way. */
static int write_config(const char *data_dir, const char *template_name, const char *path,
                        const tpl_subst *subs, int n_subs, char *err, size_t errlen) {
  char tpl_path[1024];
  snprintf(tpl_path, sizeof tpl_path, "%s/qos/%s", data_dir, template_name);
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
    size_t indent_len = strspn(line, " \t");
    const char *p = line;
    for (;;) {
      const char *first = NULL;
      int which = -1;
      for (int i = 0; i < n_subs; i++) {
        const char *at = strstr(p, subs[i].key);
        if (at && (!first || at < first)) {
          first = at;
          which = i;
        }
      }
      if (!first) {
        fputs(p, out);
        break;
      }
      fwrite(p, 1, (size_t)(first - p), out);
      put_value(out, subs[which].value, line, indent_len);
      p = first + strlen(subs[which].key);
    }
  }
  fclose(in);
  if (fclose(out) != 0) {
    snprintf(err, errlen, "cannot write %s", path);
    return -1;
  }
  return 0;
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

/* Configuration templates and built-in scenarios: an installed cfsim keeps them in
 * <prefix>/share/cfsim beside <prefix>/bin; a build tree reads them from the sources. */
static void data_dir(const char *bindir, char *out, size_t outlen) {
  char probe[1200];
  snprintf(probe, sizeof probe, "%s/../share/cfsim/qos/loopback.xml.in", bindir);
  if (access(probe, R_OK) == 0)
    snprintf(out, outlen, "%s/../share/cfsim", bindir);
  else
    snprintf(out, outlen, "%s", CFS_SOURCE_DIR);
}

/* The executable of a lineup entry: its first word, a path if it holds '/', else a program
 * beside the launcher. */
static void program_path(const cfs_lineup_entry *e, const char *bindir, char *out, size_t outlen) {
  size_t len = strcspn(e->program, " ");
  if (memchr(e->program, '/', len))
    snprintf(out, outlen, "%.*s", (int)len, e->program);
  else
    snprintf(out, outlen, "%s/%.*s", bindir, (int)len, e->program);
}

/* Every program must exist before anything starts: a mistyped run.replace path is named here
 * instead of surfacing as a registration timeout. */
/* Every program the launcher will start must be executable (external participants start
 * themselves). */
static int check_programs(const cfs_lineup *lineup, const char *bindir, char *err, size_t errlen) {
  for (int i = 0; i < lineup->n; i++) {
    if (cfs_lineup_external(&lineup->e[i])) continue;
    char bin[700];
    program_path(&lineup->e[i], bindir, bin, sizeof bin);
    if (access(bin, X_OK) != 0) {
      snprintf(err, errlen, "participant '%s': cannot execute %s: %s", lineup->e[i].name, bin,
               strerror(errno));
      return -1;
    }
  }
  return 0;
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
      fprintf(stderr,
              ME ": --fused: participant '%s' (%s) has no in-process implementation; "
                 "run it distributed\n",
              e->name, e->program);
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
  cfs_summary s = {sc->name,
                   run_id,
                   "fused",
                   run->seed,
                   res.base_rate_hz,
                   res.end_tick,
                   rc == CFS_EXIT_OK ? res.end_tick : 0,
                   res.wall_s,
                   n,
                   0,
                   rc == CFS_EXIT_OK ? "completed" : "aborted",
                   rc == CFS_EXIT_OK ? "completed" : err,
                   1};
  if (cfs_summary_write(summary, &s) != 0) fprintf(stderr, ME ": cannot write %s\n", summary);
out:
  for (int i = 0; i < n; i++)
    cfs_participant_destroy(&parts[i]);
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
    fprintf(f,
            "  {\"name\": \"%s\", \"pid\": %d, \"exit\": %d, \"max_rss_kb\": %ld, "
            "\"user_s\": %.6f, \"sys_s\": %.6f}%s\n",
            c->name, c->pid, exit_code(c), c->usage.ru_maxrss, user, sys,
            i + 1 < n_children ? "," : "");
  }
  fprintf(f, "]\n");
  fclose(f);
}

/* --hosts FILE: a multi-host run. FILE has one line per host (qos/README.md):
 *   name  address  participant[,participant...]  [interface]
 * participants by name or role ("timemaster" for the time-master); interface "auto" or a NIC
 * name (default: the interface that holds address). Each host gets DIR/cyclonedds-NAME.xml
 * from qos/lan.xml.in, listing every host's address as a unicast peer. */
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

/* Names go into file names and XML attributes; addresses into XML and shell commands. */
static int plain_word(const char *s, const char *extra) {
  if (!*s) return 0;
  for (; *s; s++)
    if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') ||
          strchr(extra, *s)))
      return 0;
  return 1;
}

static int host_assign(int *slot, int host, const host_plan *hp, const char *who, char *err,
                       size_t errlen) {
  if (*slot >= 0 && *slot != host) {
    snprintf(err, errlen, "'%s' is on two hosts (%s and %s)", who, hp->h[*slot].name,
             hp->h[host].name);
    return -1;
  }
  *slot = host;
  return 0;
}

static int hosts_load(const char *file, const cfs_lineup *lineup, host_plan *hp, char *err,
                      size_t errlen) {
  FILE *f = fopen(file, "r");
  if (!f) {
    snprintf(err, errlen, "cannot read hosts file %s: %s", file, strerror(errno));
    return -1;
  }
  memset(hp, 0, sizeof *hp);
  hp->master = -1;
  for (int i = 0; i < lineup->n; i++)
    hp->of[i] = -1;
  char line[1024], e2[512];
  int lineno = 0, rc = 0;
  while (rc == 0 && fgets(line, sizeof line, f)) {
    lineno++;
    char *hash = strchr(line, '#');
    if (hash) *hash = '\0';
    char *save = NULL, *name = strtok_r(line, " \t\r\n", &save);
    if (!name) continue;
    char *address = strtok_r(NULL, " \t\r\n", &save);
    char *members = strtok_r(NULL, " \t\r\n", &save);
    char *iface = strtok_r(NULL, " \t\r\n", &save);
    if (!members || strtok_r(NULL, " \t\r\n", &save)) {
      snprintf(e2, sizeof e2, "expected: name address participant[,participant...] [interface]");
      rc = -1;
    } else if (hp->n == MAX_HOSTS) {
      snprintf(e2, sizeof e2, "more than %d hosts", MAX_HOSTS);
      rc = -1;
    } else if (!plain_word(name, "_.-") || !plain_word(address, "_.:-") ||
               (iface && !plain_word(iface, "_.:-"))) {
      snprintf(e2, sizeof e2,
               "host name, address and interface may hold only letters, digits "
               "and _ . : -");
      rc = -1;
    }
    for (int k = 0; rc == 0 && k < hp->n; k++)
      if (strcmp(hp->h[k].name, name) == 0) {
        snprintf(e2, sizeof e2, "host '%s' is listed twice", name);
        rc = -1;
      }
    if (rc) break;
    int host = hp->n++;
    run_host *h = &hp->h[host];
    snprintf(h->name, sizeof h->name, "%s", name);
    snprintf(h->address, sizeof h->address, "%s", address);
    snprintf(h->interface, sizeof h->interface, "%s", iface ? iface : "");
    char *msave = NULL;
    for (char *who = strtok_r(members, ",", &msave); who && rc == 0;
         who = strtok_r(NULL, ",", &msave)) {
      int found = 0;
      if (strcmp(who, "timemaster") == 0) {
        found = 1;
        rc = host_assign(&hp->master, host, hp, who, e2, sizeof e2);
      }
      /* a participant's name; else every participant of that role */
      for (int i = 0; i < lineup->n && !found; i++)
        if (strcmp(lineup->e[i].name, who) == 0) {
          found = 1;
          rc = host_assign(&hp->of[i], host, hp, who, e2, sizeof e2);
        }
      int by_name = found;
      for (int i = 0; i < lineup->n && !by_name && rc == 0; i++)
        if (strcmp(lineup->e[i].role, who) == 0) {
          found = 1;
          rc = host_assign(&hp->of[i], host, hp, lineup->e[i].name, e2, sizeof e2);
        }
      if (rc == 0 && !found) {
        snprintf(e2, sizeof e2,
                 "'%s' is neither the timemaster nor a participant or role of "
                 "this scenario",
                 who);
        rc = -1;
      }
    }
  }
  fclose(f);
  if (rc) {
    snprintf(err, errlen, "hosts file %s line %d: %s", file, lineno, e2);
    return -1;
  }
  char missing[512] = "";
  size_t used = 0;
  if (hp->master < 0) used += (size_t)snprintf(missing, sizeof missing, "timemaster");
  for (int i = 0; i < lineup->n && used < sizeof missing; i++)
    if (hp->of[i] < 0)
      used += (size_t)snprintf(missing + used, sizeof missing - used, "%s%s", used ? ", " : "",
                               lineup->e[i].name);
  if (used) {
    snprintf(err, errlen, "hosts file %s places no host for: %s", file, missing);
    return -1;
  }
  return 0;
}

/* DIR/cyclonedds-NAME.xml for every host: its interface, every host a unicast peer. */
static int hosts_write_configs(host_plan *hp, const char *datadir, const char *dir, const char *tag,
                               const char *whc, char *err, size_t errlen) {
  char peers[MAX_HOSTS * 160];
  size_t used = 0;
  for (int k = 0; k < hp->n; k++)
    used += (size_t)snprintf(peers + used, sizeof peers - used, "%s<Peer address=\"%s\"/>",
                             k ? "\n" : "", hp->h[k].address);
  for (int k = 0; k < hp->n; k++) {
    run_host *h = &hp->h[k];
    char iface[160];
    if (!h->interface[0])
      snprintf(iface, sizeof iface, "address=\"%s\"", h->address);
    else if (strcmp(h->interface, "auto") == 0)
      snprintf(iface, sizeof iface, "autodetermine=\"true\"");
    else
      snprintf(iface, sizeof iface, "name=\"%s\"", h->interface);
    snprintf(h->config, sizeof h->config, "%s/cyclonedds-%s.xml", dir, h->name);
    const tpl_subst lan[] = {
        {"@TAG@", tag}, {"@INTERFACE@", iface}, {"@PEERS@", peers}, {"@WHC_HIGH_INIT@", whc}};
    if (write_config(datadir, "lan.xml.in", h->config, lan, 4, err, errlen) != 0) return -1;
  }
  return 0;
}

/* Append text to a shell command: raw (operators), or as one word, single-quoted unless it is
 * a plain word. */
static void shell_raw(char *out, size_t outlen, const char *text) {
  size_t used = strlen(out);
  snprintf(out + used, outlen - used, "%s", text);
}

static void shell_word(char *out, size_t outlen, const char *s) {
  if (plain_word(s, "_./:=,@%+-")) {
    shell_raw(out, outlen, s);
    return;
  }
  shell_raw(out, outlen, "'");
  for (char one[2] = {0, 0}; *s; s++) {
    one[0] = *s;
    shell_raw(out, outlen, *s == '\'' ? "'\\''" : one);
  }
  shell_raw(out, outlen, "'");
}

/* The shell command that starts one process on its host (the same paths on every host). */
static int host_command(char *out, size_t outlen, const char *dir, const run_host *h,
                        char *const argv[]) {
  char uri[760];
  snprintf(uri, sizeof uri, "file://%s", h->config);
  out[0] = '\0';
  shell_raw(out, outlen, "cd ");
  shell_word(out, outlen, dir);
  shell_raw(out, outlen, " && CYCLONEDDS_URI=");
  shell_word(out, outlen, uri);
  shell_raw(out, outlen, " exec");
  for (int i = 0; argv[i]; i++) {
    shell_raw(out, outlen, " ");
    shell_word(out, outlen, argv[i]);
  }
  return strlen(out) + 1 < outlen ? 0 : -1;
}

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

/* keep_fd: stays open in a local child (the time-master's report pipe). */
static pid_t start_process(process_start *ps, int host, const char *name, char *const argv[],
                           const char *dds_uri, int keep_fd) {
  /* a local participant's stderr comes through the launcher: its last line names a failure */
  if (!ps->hp) return sup_spawn(name, argv, dds_uri, keep_fd < 0, keep_fd);
  char cmd[sizeof ps->cmd[0]];
  if (host_command(cmd, sizeof cmd, ps->dir, &ps->hp->h[host], argv) != 0) {
    errno = ENAMETOOLONG;
    return -1;
  }
  if (ps->print_only) {
    int k = ps->n_cmds++;
    ps->cmd_host[k] = host;
    snprintf(ps->cmd_name[k], sizeof ps->cmd_name[k], "%s", name);
    memcpy(ps->cmd[k], cmd, sizeof cmd);
    return 0;
  }
  /* UNTESTED (no ssh hosts here): -tt gives the remote process a terminal, so it gets SIGHUP
   * when this ssh goes away (Ctrl-C or a kill here stops the remote side too) */
  char *ssh[] = {"ssh", "-n", "-tt", "-o", "BatchMode=yes", (char *)ps->hp->h[host].address,
                 cmd,   NULL};
  return sup_spawn(name, ssh, NULL, 0, -1);
}

/* --print: per host, the commands that start its processes by hand. */
static void print_host_commands(const process_start *ps, const char *scenario_name,
                                double start_timeout_s) {
  printf("# cfsim: multi-host run of '%s', run directory %s\n"
         "# Copy the run directory to the same path on every host (it holds the resolved scenario\n"
         "# and one Cyclone configuration per host; the programs must be at the same paths too),\n"
         "# then run each command in its own shell on its host, all within %.0f s\n"
         "# (run.start_timeout_s). The time-master writes summary.json, the recorder run.cbor.\n",
         scenario_name, ps->dir, start_timeout_s);
  for (int k = 0; k < ps->hp->n; k++) {
    printf("# host %s %s:", ps->hp->h[k].name, ps->hp->h[k].address);
    for (int i = 0; i < ps->n_cmds; i++)
      if (ps->cmd_host[i] == k) printf(" %s", ps->cmd_name[i]);
    printf("\n");
    for (int i = 0; i < ps->n_cmds; i++)
      if (ps->cmd_host[i] == k) printf("%s\n", ps->cmd[i]);
  }
}

/* Run a command to its end (ssh set-up steps); 0 if it exited 0. */
static int run_to_end(char *const argv[]) {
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

/* UNTESTED (no ssh hosts here): the run directory to the same path on every host. */
static int copy_run_dir(const host_plan *hp, const char *dir, const char *scn, char *err,
                        size_t errlen) {
  for (int k = 0; k < hp->n; k++) {
    const run_host *h = &hp->h[k];
    char target[700], mkdir_cmd[800] = "mkdir -p ";
    snprintf(target, sizeof target, "%s:%s/", h->address, dir);
    shell_word(mkdir_cmd, sizeof mkdir_cmd, dir);
    char *mk[] = {"ssh", "-n", "-o", "BatchMode=yes", (char *)h->address, mkdir_cmd, NULL};
    char *cp[] = {"scp", "-q", "-o", "BatchMode=yes", (char *)scn, (char *)h->config, target, NULL};
    if (run_to_end(mk) != 0 || run_to_end(cp) != 0) {
      snprintf(err, errlen, "cannot copy the run directory to host %s (%s) over ssh", h->name,
               h->address);
      return -1;
    }
  }
  return 0;
}

/* --external P: the participants named P, or of role P, become external like a scenario's
 * "name:external" client: the launcher starts nobody for them. */
static int mark_external(cfs_lineup *lineup, const char *const *external, int n_external, char *err,
                         size_t errlen) {
  for (int i = 0; i < n_external; i++) {
    int found = 0;
    for (int k = 0; k < lineup->n; k++) {
      cfs_lineup_entry *e = &lineup->e[k];
      if (strcmp(e->name, external[i]) != 0 && strcmp(e->role, external[i]) != 0) continue;
      snprintf(e->program, sizeof e->program, "%s", CFS_LINEUP_EXTERNAL);
      found = 1;
    }
    if (!found) {
      snprintf(err, errlen, "--external %s: no participant of that name or role in this run",
               external[i]);
      return -1;
    }
  }
  return 0;
}

/* --secure: DDS Security material for the run's roles in DIR/secure (made by
 * qos/secure/cfsim-secure.sh, which keeps what is already there and valid). */
static int secure_prepare(const char *dir, const cfs_lineup *lineup, char *err, size_t errlen) {
  char script[1024], out[700];
  snprintf(script, sizeof script, "%s/qos/secure/cfsim-secure.sh", CFS_SOURCE_DIR);
  snprintf(out, sizeof out, "%s/secure", dir);
  char *argv[CFS_MAX_LINEUP + 5] = {"bash", script, out, "timemaster"};
  int k = 4;
  for (int i = 0; i < lineup->n; i++) {
    int seen = 0;
    for (int j = 3; j < k && !seen; j++)
      seen = strcmp(argv[j], lineup->e[i].role) == 0;
    if (!seen) argv[k++] = (char *)lineup->e[i].role;
  }
  argv[k] = NULL;
  if (run_to_end(argv) != 0) {
    snprintf(err, errlen, "--secure: cannot make the security material in %s (%s failed)", out,
             script);
    return -1;
  }
  return 0;
}

/* A role's CYCLONEDDS_URI under --secure: the run's configuration plus the role's identity,
 * permissions and security plugins (Cyclone merges the list). */
static int secure_uri(char *out, size_t outlen, const char *run_uri, const char *dir_abs,
                      const char *role) {
  int n = snprintf(out, outlen, "%s,file://%s/secure/%s/cyclonedds.xml", run_uri, dir_abs, role);
  return n > 0 && (size_t)n < outlen ? 0 : -1;
}

/* A completed run ends with one line: scenario, simulated and wall time, real-time factor, exit
 * reason and run directory (nothing when summary.json is elsewhere: another host's). */
static void print_summary_line(const char *summary, const char *dir) {
  char line[2048];
  if (cfs_summary_line(summary, dir, line, sizeof line) == 0) printf(ME ": %s\n", line);
  fflush(stdout);
}

static void usage(FILE *out) {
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
          "                 (material in DIR/secure, made once by qos/secure/cfsim-secure.sh)\n",
          cfs_version_command("cfsim-launch"));
}

int main(int argc, char **argv) {
  /* -h, --help and --version, the same in every cfsim program */
  int standard = cfs_version_standard_options(argc, argv, "cfsim-launch", usage);
  if (standard >= 0) return standard;
  int bad_rc = CFS_EXIT_USAGE; /* of the bad: path; error: makes it CFS_EXIT_ERROR */
  const char *out_dir = NULL;
  char *sets[80];
  const char *set_where[80]; /* "--set", or the option that stands for the parameter */
  int n_sets = 0, isolate = 0, fused = 0, print_only = 0, secure = 0;
  const char *hosts_file = NULL;
  const char *external[8];
  int n_external = 0, open_run = 0;
  char window_set[CFS_SCN_VALLEN + 16], realtime_set[CFS_SCN_VALLEN + 16];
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
    if ((c == 's' || c == 'w' || c == 'r') && n_sets >= 78) {
      fprintf(stderr, ME ": too many --set options\n");
      return CFS_EXIT_USAGE;
    }
    switch (c) {
    case 'o':
      out_dir = optarg;
      break;
    case 's':
      set_where[n_sets] = "--set";
      sets[n_sets++] = optarg;
      break;
    case 'w':
      snprintf(window_set, sizeof window_set, "run.window=%s", optarg);
      set_where[n_sets] = "--window";
      sets[n_sets++] = window_set;
      break;
    case 'r':
      snprintf(realtime_set, sizeof realtime_set, "run.realtime=%s", optarg);
      set_where[n_sets] = "--realtime";
      sets[n_sets++] = realtime_set;
      break;
    case 'i':
      isolate = 1;
      break;
    case 'f':
      fused = 1;
      break;
    case 'H':
      hosts_file = optarg;
      break;
    case 'P':
      print_only = 1;
      break;
    case 'x':
      if (n_external == (int)(sizeof external / sizeof external[0])) {
        fprintf(stderr, ME ": too many --external options\n");
        return CFS_EXIT_USAGE;
      }
      external[n_external++] = optarg;
      open_run = 1;
      break;
    case 'O':
      open_run = 1;
      break;
    case 'S':
      secure = 1;
      break;
    case 'h':
      usage(stdout);
      return 0;
    default:
      usage(stderr);
      return CFS_EXIT_USAGE;
    }
  }
  if (optind != argc - 1) {
    usage(stderr);
    return CFS_EXIT_USAGE;
  }
  if ((print_only && !hosts_file) || (hosts_file && (isolate || fused))) {
    fprintf(stderr, ME ": --print needs --hosts; --hosts excludes --isolate and --fused\n");
    return CFS_EXIT_USAGE;
  }
  if (open_run && (hosts_file || isolate || fused)) {
    /* an external program must share the launcher's network and cannot run fused */
    fprintf(stderr, ME ": --open and --external exclude --hosts, --isolate and --fused\n");
    return CFS_EXIT_USAGE;
  }
  if (secure && (fused || hosts_file)) {
    /* --fused has no DDS; across hosts the material would have to be copied (not done) */
    fprintf(stderr, ME ": --secure excludes --fused and --hosts\n");
    return CFS_EXIT_USAGE;
  }
  const char *scenario = argv[optind];
  char err[1024];
  cfs_scenario sc;
  cfs_run_params run;
  cfs_lineup lineup;
  char bindir[512], datadir[600];
  bin_dir(bindir, sizeof bindir);
  data_dir(bindir, datadir, sizeof datadir);
  if (!getenv("CFSIM_SCENARIO_DIR")) {
    char scenario_dir[700];
    snprintf(scenario_dir, sizeof scenario_dir, "%s/%s", datadir,
             strcmp(datadir, CFS_SOURCE_DIR) == 0 ? "services/scenarios" : "scenarios");
    setenv("CFSIM_SCENARIO_DIR", scenario_dir, 1);
  }
  if (cfs_scenario_load(&sc, scenario, err, sizeof err) != 0) goto bad_nofree;
  for (int i = 0; i < n_sets; i++)
    if (cfs_scenario_set_at(&sc, sets[i], set_where[i], err, sizeof err) != 0) goto bad;
  if (cfs_registry_check(&sc, err, sizeof err) != 0 ||
      cfs_run_params_load(&sc, &run, err, sizeof err) != 0 ||
      cfs_lineup_build(&sc, &run, &lineup, err, sizeof err) != 0 ||
      mark_external(&lineup, external, n_external, err, sizeof err) != 0 ||
      (!hosts_file && check_programs(&lineup, bindir, err, sizeof err) != 0))
    goto bad;
  /* every DDS writer's history must fit the templates' ceiling (Cyclone refuses it otherwise) */
  char whc[32];
  int n_types = 0;
  size_t largest = 0;
  const cfs_type_info *types = cfs_types_all(&n_types);
  for (int i = 0; i < n_types; i++)
    if (types[i].size > largest) largest = types[i].size;
  if (!fused && cfs_run_check_whc(&run, largest, open_run, err, sizeof err) != 0) goto bad;

  char dir[512], path[700] = "", cfg[700], scn[700], summary[700], logp[700], dir_abs[512] = "";
  char uri[1400]; /* --secure: one process's CYCLONEDDS_URI */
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
    goto error;
  }
  if (hosts_file) {
    /* the commands for other hosts name it: absolute */
    char *abs = realpath(dir, NULL);
    if (!abs || strlen(abs) >= sizeof dir) {
      free(abs);
      snprintf(err, sizeof err, "run directory %s: no usable absolute path", dir);
      goto error;
    }
    snprintf(dir, sizeof dir, "%s", abs);
    free(abs);
  }
  snprintf(scn, sizeof scn, "%s/scenario.yaml", dir);
  snprintf(summary, sizeof summary, "%s/summary.json", dir);
  snprintf(logp, sizeof logp, "%s/run.cbor", dir);
  snprintf(cfg, sizeof cfg, "%s/cyclonedds.xml", dir);
  unlink(summary);
  if (cfs_scenario_write(&sc, scn, err, sizeof err) != 0) goto error;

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
  /* DDSI 2.3's domain tag is Cyclone's; a Cyclone participant ignores one that sends another
   * tag or none, and other vendors (Fast DDS 2.9) send none: a run with an external
   * participant is untagged, and only runs in the same network and domain see each other */
  if (open_run) tag[0] = '\0';
  snprintf(whc, sizeof whc, "%ld B", cfs_run_whc_high_init(&run, largest, open_run));
  if (fused) {
    int frc = run_fused(&sc, &run, &lineup, logp, summary, run_id);
    if (frc == CFS_EXIT_OK) print_summary_line(summary, dir);
    cfs_scenario_free(&sc);
    return frc;
  }
  static process_start ps; /* large: command buffers for every process */
  host_plan hp;
  ps.dir = dir;
  if (hosts_file) {
    if (hosts_load(hosts_file, &lineup, &hp, err, sizeof err) != 0 ||
        hosts_write_configs(&hp, datadir, dir, tag, whc, err, sizeof err) != 0)
      goto bad;
    ps.hp = &hp;
    ps.print_only = print_only;
    if (!print_only && copy_run_dir(&hp, dir, scn, err, sizeof err) != 0) goto error;
  } else {
    const tpl_subst loopback[] = {{"@TAG@", tag}, {"@WHC_HIGH_INIT@", whc}};
    if (write_config(datadir, "loopback.xml.in", cfg, loopback, 2, err, sizeof err) != 0)
      goto error;
    snprintf(path, sizeof path, "file://%s", cfg);
    if (cfg[0] != '/') {
      char cwd[512];
      if (getcwd(cwd, sizeof cwd)) snprintf(path, sizeof path, "file://%s/%s", cwd, cfg);
    }
    /* CYCLONEDDS_URI is a comma-separated list: a comma in the path would split it */
    if (strchr(path, ',')) {
      snprintf(err, sizeof err, "run directory '%s': its path must not contain ','", dir);
      goto bad;
    }
    setenv("CYCLONEDDS_URI", path, 1);
    if (secure) {
      char *abs = realpath(dir, NULL);
      int bad = !abs || strlen(abs) >= sizeof dir || strchr(abs, ',');
      if (!bad) snprintf(dir_abs, sizeof dir_abs, "%s", abs);
      free(abs);
      if (bad) {
        snprintf(err, sizeof err, "run directory %s: no usable absolute path for --secure", dir);
        goto error;
      }
      if (secure_prepare(dir_abs, &lineup, err, sizeof err) != 0) goto error;
    }
    if (isolate) isolate_network();
  }

  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGHUP, &sa, NULL);

  /* local processes are supervised: the launcher reports their exits and freezes to the
   * time-master through a pipe (supervise.h) */
  int report[2] = {-1, -1};
  char report_fd[16] = "", supervised[CFS_MAX_LINEUP * 65] = "";
  if (!hosts_file) {
    if (sup_init() != 0 || pipe2(report, O_CLOEXEC) != 0) {
      snprintf(err, sizeof err, "cannot set up supervision: %s", strerror(errno));
      goto error;
    }
    snprintf(report_fd, sizeof report_fd, "%d", report[0]);
    size_t used = 0;
    for (int i = 0; i < lineup.n && used < sizeof supervised; i++)
      if (!cfs_lineup_external(&lineup.e[i]))
        used += (size_t)snprintf(supervised + used, sizeof supervised - used, "%s%s",
                                 used ? "," : "", lineup.e[i].name);
  }
  char master_bin[600];
  snprintf(master_bin, sizeof master_bin, "%s/cfsim-timemaster", bindir);
  char *margv[16] = {master_bin, "--scenario", scn, "--run-id", run_id, "--summary", summary};
  int mk = 7;
  /* the time-master draws a bar on a terminal, plain lines elsewhere */
  if (!print_only) margv[mk++] = "--progress";
  if (report_fd[0]) {
    margv[mk++] = "--supervisor-fd";
    margv[mk++] = report_fd;
    if (supervised[0]) {
      margv[mk++] = "--supervised";
      margv[mk++] = supervised;
    }
  }
  margv[mk] = NULL;
  if (secure && secure_uri(uri, sizeof uri, path, dir_abs, "timemaster") != 0) {
    snprintf(err, sizeof err, "run directory %s: path too long for --secure", dir);
    goto bad;
  }
  if (start_process(&ps, hosts_file ? hp.master : 0, "timemaster", margv, secure ? uri : NULL,
                    report[0]) < 0) {
    snprintf(err, sizeof err, "cannot start a process: %s", strerror(errno));
    goto error;
  }
  if (report[0] >= 0) close(report[0]); /* the time-master's end */
  for (int i = 0; i < lineup.n; i++) {
    const cfs_lineup_entry *e = &lineup.e[i];
    if (cfs_lineup_external(e)) { /* joins by itself: libcfsim-client, another vendor's client */
      fprintf(stderr,
              ME ": not starting '%s' (%s): start it within %.0f s with --scenario %s --name %s "
                 "(%s%s)\n",
              e->name, e->role, run.start_timeout_s, scn, e->name,
              open_run  ? "DDS domain 0, no discovery tag"
              : path[0] ? "CYCLONEDDS_URI="
                        : "its host's DDS configuration",
              open_run ? "" : path);
      continue;
    }
    /* a client spec may carry arguments: "name:program --flag value" */
    char prog[sizeof e->program], bin[700];
    snprintf(prog, sizeof prog, "%s", e->program);
    char *extra[16];
    int n_extra = 0;
    char *save = NULL;
    strtok_r(prog, " ", &save);
    program_path(e, bindir, bin, sizeof bin);
    char *word;
    while ((word = strtok_r(NULL, " ", &save)) != NULL && n_extra < 16)
      extra[n_extra++] = word;
    char *pargv[32] = {bin, "--scenario", scn, "--name", (char *)e->name};
    int k = 5;
    if (strcmp(e->role, "recorder") == 0) {
      pargv[k++] = "--log";
      pargv[k++] = logp;
    }
    for (int j = 0; j < n_extra; j++)
      pargv[k++] = extra[j];
    pargv[k] = NULL;
    if (secure && secure_uri(uri, sizeof uri, path, dir_abs, e->role) != 0) {
      snprintf(err, sizeof err, "run directory %s: path too long for --secure", dir);
      sup_signal_all(SIGKILL);
      sup_wait_all(1.0);
      goto bad;
    }
    if (start_process(&ps, hosts_file ? hp.of[i] : 0, e->name, pargv, secure ? uri : NULL, -1) <
        0) {
      snprintf(err, sizeof err, "cannot start a process: %s", strerror(errno));
      sup_signal_all(SIGKILL);
      sup_wait_all(1.0);
      goto error;
    }
  }

  if (print_only) {
    print_host_commands(&ps, sc.name, run.start_timeout_s);
    cfs_scenario_free(&sc);
    return fflush(stdout) == 0 ? 0 : CFS_EXIT_ERROR;
  }

  /* who is who, for users and tests that need a PID (never kill by name) */
  char pids_path[700];
  snprintf(pids_path, sizeof pids_path, "%s/pids", dir);
  FILE *pf = fopen(pids_path, "w");
  if (pf) {
    for (int i = 0; i < n_children; i++)
      fprintf(pf, "%s %d\n", children[i].name, children[i].pid);
    fclose(pf);
  }

  /* supervise: the master decides the outcome; the others follow its Stop or Abort. The
   * launcher reports a participant that exits or freezes (SIGCHLD, waitpid) to the master at
   * once, and ends what is left after the master (supervise.h). */
  const child *master = &children[0];
  sup_plan plan = {report[1], run.stall_timeout_s + 5.0, &got_signal};
  sup_outcome outcome;
  sup_supervise(&plan, &outcome);
  if (got_signal) {
    fprintf(stderr, "\n" ME ": interrupted, stopping %d processes\n", sup_running());
    /* the time-master aborts the run (everyone exits, the recorder closes its log with the
     * reason); whoever is still there after a second is terminated, then killed */
    if (!children[0].exited) kill(children[0].pid, SIGTERM);
    sup_wait_all(1.0);
    if (report[1] >= 0) close(report[1]);
    cfs_scenario_free(&sc);
    return 128 + got_signal;
  }
  if (report[1] >= 0) close(report[1]);
  char procs_path[700];
  snprintf(procs_path, sizeof procs_path, "%s/processes.json", dir);
  write_processes(procs_path);
  int rc = exit_code(master);
  if (outcome.master[0]) {
    /* the time-master died: the run is aborted all the same, and said so where it would */
    rc = CFS_EXIT_ABORTED;
    cfs_summary ds = {sc.name,  run_id, "distributed", run.seed,       0, 0, 0, 0,
                      lineup.n, 0,      "aborted",     outcome.master, 1};
    if (!hosts_file && cfs_summary_write(summary, &ds) != 0)
      fprintf(stderr, ME ": cannot write %s\n", summary);
  }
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
    char why[800] = "";
    if (outcome.master[0])
      snprintf(why, sizeof why, ": %s", outcome.master);
    else if (cfs_summary_field(summary, "reason", why + 2, sizeof why - 2) == 0)
      memcpy(why, ": ", 2);
    if (outcome.master[0])
      fprintf(stderr, ME ": '%s' aborted%s", sc.name, why);
    else
      fprintf(stderr, ME ": '%s' failed (time-master exit %d)%s", sc.name, exit_code(master), why);
    if (outcome.killed[0])
      fprintf(stderr, "; killed (frozen, or still running %.1f s after the time-master): %s",
              SUP_ABORT_GRACE_S, outcome.killed);
    fprintf(stderr, "; run directory %s\n", dir);
  }
  if (rc == 0) print_summary_line(summary, dir);
  if (hosts_file) {
    int rec = -1;
    for (int i = 0; i < lineup.n; i++)
      if (strcmp(lineup.e[i].role, "recorder") == 0) rec = hp.of[i];
    fprintf(stderr, ME ": note: on host %s: %s/summary.json", hp.h[hp.master].name, dir);
    if (rec >= 0) fprintf(stderr, "; on host %s: %s/run.cbor", hp.h[rec].name, dir);
    fprintf(stderr, "\n");
  }
  cfs_scenario_free(&sc);
  return rc;
error: /* the machine failed us (a directory, a file, a process): 1; bad input is 2 */
  bad_rc = CFS_EXIT_ERROR;
bad:
  cfs_scenario_free(&sc);
bad_nofree:
  fprintf(stderr, ME ": %s\n", err);
  return bad_rc;
}
