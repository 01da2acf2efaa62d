/* rundir: a run's configuration and its run directory (rundir.h). */
#define _GNU_SOURCE
#include "rundir.h"

#include <errno.h>
#include <fcntl.h>
#include <net/if.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cfs_build.h"
#include "cfs_registry.h"
#include "cfs_types.h"

#define ME "cfsim run"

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

static void put_value(FILE *out, const char *value, const char *indent, size_t indent_len) {
  for (const char *v = value; *v; v++) {
    fputc(*v, out);
    if (*v == '\n' && v[1]) fwrite(indent, 1, indent_len, out);
  }
}

/* One function for every template (loopback, LAN), so they are filled the same way. */
int rundir_write_config(const char *data_dir, const char *template_name, const char *path,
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

void rundir_isolate_network(void) {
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

void rundir_program_path(const cfs_lineup_entry *e, const char *bindir, char *out, size_t outlen) {
  size_t len = strcspn(e->program, " ");
  if (memchr(e->program, '/', len))
    snprintf(out, outlen, "%.*s", (int)len, e->program);
  else
    snprintf(out, outlen, "%s/%.*s", bindir, (int)len, e->program);
}

/* Every program the launcher will start must be executable before anything starts: a mistyped
 * run.replace path is named here instead of surfacing as a registration timeout (external
 * participants start themselves). */
static int check_programs(const cfs_lineup *lineup, const char *bindir, char *err, size_t errlen) {
  for (int i = 0; i < lineup->n; i++) {
    if (cfs_lineup_external(&lineup->e[i])) continue;
    char bin[700];
    rundir_program_path(&lineup->e[i], bindir, bin, sizeof bin);
    if (access(bin, X_OK) != 0) {
      snprintf(err, errlen, "participant '%s': cannot execute %s: %s", lineup->e[i].name, bin,
               strerror(errno));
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

int rundir_configure(launch_run *r, const launch_options *o, char *err, size_t errlen) {
  memset(r, 0, sizeof *r);
  bin_dir(r->bindir, sizeof r->bindir);
  data_dir(r->bindir, r->datadir, sizeof r->datadir);
  if (!getenv("CFSIM_SCENARIO_DIR")) {
    char scenario_dir[700];
    snprintf(scenario_dir, sizeof scenario_dir, "%s/%s", r->datadir,
             strcmp(r->datadir, CFS_SOURCE_DIR) == 0 ? "services/scenarios" : "scenarios");
    setenv("CFSIM_SCENARIO_DIR", scenario_dir, 1);
  }
  if (cfs_scenario_load(&r->sc, o->scenario, err, errlen) != 0) return CFS_EXIT_USAGE;
  r->sc_loaded = 1;
  for (int i = 0; i < o->n_sets; i++)
    if (cfs_scenario_set_at(&r->sc, o->sets[i], o->set_where[i], err, errlen) != 0)
      return CFS_EXIT_USAGE;
  if (cfs_registry_check(&r->sc, err, errlen) != 0 ||
      cfs_run_params_load(&r->sc, &r->run, err, errlen) != 0 ||
      cfs_lineup_build(&r->sc, &r->run, &r->lineup, err, errlen) != 0 ||
      mark_external(&r->lineup, o->external, o->n_external, err, errlen) != 0 ||
      (!o->hosts_file && check_programs(&r->lineup, r->bindir, err, errlen) != 0))
    return CFS_EXIT_USAGE;
  /* every DDS writer's history must fit the templates' ceiling (Cyclone refuses it otherwise) */
  int n_types = 0;
  const cfs_type_info *types = cfs_types_all(&n_types);
  for (int i = 0; i < n_types; i++)
    if (types[i].size > r->largest_sample) r->largest_sample = types[i].size;
  if (!o->fused && cfs_run_check_whc(&r->run, r->largest_sample, o->open_run, err, errlen) != 0)
    return CFS_EXIT_USAGE;
  return CFS_EXIT_OK;
}

int rundir_create(launch_run *r, const launch_options *o, char *err, size_t errlen) {
  if (o->out_dir) {
    snprintf(r->dir, sizeof r->dir, "%s", o->out_dir);
  } else {
    char flat[64];
    snprintf(flat, sizeof flat, "%s", r->sc.name);
    for (char *p = flat; *p; p++)
      if (*p == '/') *p = '-';
    snprintf(r->dir, sizeof r->dir, "out/%s", flat);
  }
  if (mkdirs(r->dir) != 0) {
    snprintf(err, errlen, "cannot create run directory %s: %s", r->dir, strerror(errno));
    return CFS_EXIT_ERROR;
  }
  if (o->hosts_file) {
    /* the commands for other hosts name it: absolute */
    char *abs = realpath(r->dir, NULL);
    if (!abs || strlen(abs) >= sizeof r->dir) {
      free(abs);
      snprintf(err, errlen, "run directory %s: no usable absolute path", r->dir);
      return CFS_EXIT_ERROR;
    }
    snprintf(r->dir, sizeof r->dir, "%s", abs);
    free(abs);
  }
  snprintf(r->scn, sizeof r->scn, "%s/scenario.yaml", r->dir);
  snprintf(r->summary, sizeof r->summary, "%s/summary.json", r->dir);
  snprintf(r->logp, sizeof r->logp, "%s/run.cbor", r->dir);
  snprintf(r->cfg, sizeof r->cfg, "%s/cyclonedds.xml", r->dir);
  unlink(r->summary);
  if (cfs_scenario_write(&r->sc, r->scn, err, errlen) != 0) return CFS_EXIT_ERROR;

  /* a discovery tag no other run on this machine can share */
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  unsigned rnd = 0;
  int ufd = open("/dev/urandom", O_RDONLY);
  if (ufd >= 0) {
    if (read(ufd, &rnd, sizeof rnd) != (ssize_t)sizeof rnd) rnd = 0;
    close(ufd);
  }
  snprintf(r->run_id, sizeof r->run_id, "%lx-%x-%08x", (long)ts.tv_sec, (unsigned)getpid(), rnd);
  snprintf(r->tag, sizeof r->tag, "cfsim-%s", r->run_id);
  /* DDSI 2.3's domain tag is Cyclone's; a Cyclone participant ignores one that sends another
   * tag or none, and other vendors (Fast DDS 2.9) send none: a run with an external
   * participant is untagged, and only runs in the same network and domain see each other */
  if (o->open_run) r->tag[0] = '\0';
  snprintf(r->whc, sizeof r->whc, "%ld B",
           cfs_run_whc_high_init(&r->run, r->largest_sample, o->open_run));
  return CFS_EXIT_OK;
}

int rundir_write_loopback(launch_run *r, char *err, size_t errlen) {
  const tpl_subst loopback[] = {{"@TAG@", r->tag}, {"@WHC_HIGH_INIT@", r->whc}};
  if (rundir_write_config(r->datadir, "loopback.xml.in", r->cfg, loopback, 2, err, errlen) != 0)
    return CFS_EXIT_ERROR;
  snprintf(r->dds_uri, sizeof r->dds_uri, "file://%s", r->cfg);
  if (r->cfg[0] != '/') {
    char cwd[512];
    if (getcwd(cwd, sizeof cwd))
      snprintf(r->dds_uri, sizeof r->dds_uri, "file://%s/%s", cwd, r->cfg);
  }
  /* CYCLONEDDS_URI is a comma-separated list: a comma in the path would split it */
  if (strchr(r->dds_uri, ',')) {
    snprintf(err, errlen, "run directory '%s': its path must not contain ','", r->dir);
    return CFS_EXIT_USAGE;
  }
  setenv("CYCLONEDDS_URI", r->dds_uri, 1);
  return CFS_EXIT_OK;
}

void rundir_free(launch_run *r) {
  if (r->sc_loaded) cfs_scenario_free(&r->sc);
  r->sc_loaded = 0;
}
