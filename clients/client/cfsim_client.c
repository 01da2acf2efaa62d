/* libcfsim-client: the agnostic participant as a library (see cfsim_client.h). */
#define _XOPEN_SOURCE 700 /* nftw */
#define _DEFAULT_SOURCE   /* usleep, realpath, mkdtemp */
#include "cfsim_client.h"
#include "cfsim_client_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cfs_build.h"
#include "cfs_episode.h"
#include "cfs_node.h"
#include "cfs_registry.h"
#include "cfs_sched.h"
#include "cfs_time.h"

#define DEFAULT_SCENARIO "policy/hover"
#define DEFAULT_NAME "policy"
#define DEFAULT_RATE_HZ 48

struct cfsim_client {
  char run_dir[512];
  int own_dir; /* run_dir is a temporary directory of ours: removed on close */
  char name[64];
  pid_t launcher; /* 0 when joining a run started elsewhere */
  cfs_scenario sc;
  int have_sc;
  cfs_run_params run;
  cfs_node *node;
  int r_state, w_action;
  int action_level;     /* run.action: what the actions become (cfsim_sample_of_action) */
  int64_t period;       /* client step, base ticks */
  int64_t state_period; /* producer period of the state topic */
  int64_t end_tick;
  uint32_t base_rate_hz;
  int n_vehicles;
  uint32_t episode;
  int64_t tick; /* tick of the observation last returned */
  int have_obs, done;
  cfsim_State *states;          /* per vehicle: the last observation */
  cfsim_action_sample *samples; /* per vehicle: the step's actions as samples */
  char err[1024];
};

static int fail(cfsim_client *c, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int fail(cfsim_client *c, int code, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(c->err, sizeof c->err, fmt, ap);
  va_end(ap);
  return code;
}

const char *cfsim_client_error(const cfsim_client *c) {
  return c ? c->err : "no client";
}
int cfsim_client_vehicles(const cfsim_client *c) {
  return c->n_vehicles;
}
double cfsim_client_dt(const cfsim_client *c) {
  return (double)c->period / c->base_rate_hz;
}
uint32_t cfsim_client_episode(const cfsim_client *c) {
  return c->episode;
}
const char *cfsim_client_run_dir(const cfsim_client *c) {
  return c->run_dir;
}

/* ---- starting or joining the run ---------------------------------------------------------- */

static int file_exists(const char *dir, const char *name) {
  char path[700];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  return access(path, F_OK) == 0;
}

/* The launcher's last words, for an error message. */
static void launcher_tail(const cfsim_client *c, char *out, size_t outlen) {
  char path[700], buf[4096];
  snprintf(path, sizeof path, "%s/launcher.log", c->run_dir);
  out[0] = '\0';
  FILE *f = fopen(path, "r");
  if (!f) return;
  size_t n = fread(buf, 1, sizeof buf - 1, f);
  fclose(f);
  buf[n] = '\0';
  while (n > 0 && (buf[n - 1] == '\n' || buf[n - 1] == '\r'))
    buf[--n] = '\0';
  char *last = strrchr(buf, '\n');
  snprintf(out, outlen, "%s", last ? last + 1 : buf);
}

static int launch(cfsim_client *c, const cfsim_client_config *cfg) {
  char bin[600], launcher[700];
  const char *dir = cfg->bin_dir ? cfg->bin_dir : getenv("CFSIM_BIN");
  snprintf(bin, sizeof bin, "%s", dir && dir[0] ? dir : CFS_BIN_DIR);
  snprintf(launcher, sizeof launcher, "%s/cfsim-launch", bin);
  if (access(launcher, X_OK) != 0)
    return fail(c, CFSIM_CLIENT_ELAUNCH, "cannot run %s: %s (set bin_dir or CFSIM_BIN)", launcher,
                strerror(errno));
  char pids[700], log[700];
  snprintf(pids, sizeof pids, "%s/pids", c->run_dir);
  snprintf(log, sizeof log, "%s/launcher.log", c->run_dir);
  unlink(pids); /* a stale one from an earlier run in the same directory would fool the wait */
  const char *argv[8 + 2 * 64];
  int k = 0;
  argv[k++] = launcher;
  argv[k++] = cfg->scenario ? cfg->scenario : DEFAULT_SCENARIO;
  argv[k++] = "--out";
  argv[k++] = c->run_dir;
  if (cfg->n_sets < 0 || cfg->n_sets > 64)
    return fail(c, CFSIM_CLIENT_EINVAL, "n_sets = %d: 0..64", cfg->n_sets);
  for (int i = 0; i < cfg->n_sets; i++) {
    argv[k++] = "--set";
    argv[k++] = cfg->sets[i];
  }
  argv[k] = NULL;
  pid_t pid = fork();
  if (pid < 0) return fail(c, CFSIM_CLIENT_ELAUNCH, "fork: %s", strerror(errno));
  if (pid == 0) {
    int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    execv(launcher, (char *const *)argv);
    _exit(127);
  }
  c->launcher = pid;
  /* the launcher has written the scenario and the DDS configuration when it lists its pids */
  double deadline = cfs_now_s() + 30.0;
  while (!file_exists(c->run_dir, "pids")) {
    int status;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      c->launcher = 0;
      char tail[600];
      launcher_tail(c, tail, sizeof tail);
      return fail(c, CFSIM_CLIENT_ELAUNCH, "cfsim-launch exited (status %d): %s",
                  WIFEXITED(status) ? WEXITSTATUS(status) : -1, tail);
    }
    if (cfs_now_s() > deadline)
      return fail(c, CFSIM_CLIENT_ELAUNCH, "cfsim-launch did not start the run within 30 s");
    usleep(2000);
  }
  return 0;
}

static int join_run(cfsim_client *c, const cfsim_client_config *cfg) {
  char path[700], uri[720];
  snprintf(path, sizeof path, "%s/cyclonedds.xml", c->run_dir);
  if (access(path, R_OK) != 0)
    return fail(c, CFSIM_CLIENT_ELAUNCH, "%s: %s (is a run going in %s?)", path, strerror(errno),
                c->run_dir);
  char *abs = realpath(path, NULL);
  if (!abs) return fail(c, CFSIM_CLIENT_ELAUNCH, "%s: %s", path, strerror(errno));
  snprintf(uri, sizeof uri, "file://%s", abs);
  free(abs);
  setenv("CYCLONEDDS_URI", uri, 1); /* read when this process creates its DDS domain */

  char err[1024];
  snprintf(path, sizeof path, "%s/scenario.yaml", c->run_dir);
  if (cfs_scenario_load(&c->sc, path, err, sizeof err) != 0)
    return fail(c, CFSIM_CLIENT_ELAUNCH, "%s", err);
  c->have_sc = 1;
  cfs_lineup lineup;
  if (cfs_run_params_load(&c->sc, &c->run, err, sizeof err) != 0 ||
      cfs_lineup_build(&c->sc, &c->run, &lineup, err, sizeof err) != 0)
    return fail(c, CFSIM_CLIENT_ELAUNCH, "%s", err);
  const cfs_lineup_entry *me = NULL;
  for (int i = 0; i < lineup.n; i++)
    if (strcmp(lineup.e[i].name, c->name) == 0) me = &lineup.e[i];
  if (!me || !cfs_lineup_external(me))
    return fail(c, CFSIM_CLIENT_ELAUNCH,
                "scenario '%s' has no external participant '%s' (clients: [%s:external])",
                c->sc.name, c->name, c->name);

  uint32_t rate = cfg->rate_hz ? cfg->rate_hz : DEFAULT_RATE_HZ;
  c->n_vehicles = (int)c->run.vehicles;
  c->states = calloc((size_t)c->n_vehicles, sizeof *c->states);
  c->samples = calloc((size_t)c->n_vehicles, sizeof *c->samples);
  if (!c->states || !c->samples) return fail(c, CFSIM_CLIENT_ERUN, "out of memory");
  c->action_level = c->run.action;
  const cfsim_action_port port = cfsim_action_port_of(c->action_level);
  cfs_node_config nc = {c->name, me->role, &c->run, cfs_scenario_digest(&c->sc), CFS_TYPE_HASH};
  cfs_start_info start;
  if (!(c->node = cfs_node_create(&nc, err, sizeof err)) ||
      (c->r_state = cfs_node_add_reader(c->node, "state", "State", err, sizeof err)) < 0 ||
      (c->w_action =
           cfs_node_add_writer(c->node, port.topic, port.type, rate, 0, err, sizeof err)) < 0 ||
      cfs_node_enable_episode_requests(c->node, err, sizeof err) != 0)
    return fail(c, CFSIM_CLIENT_ERUN, "%s", err);
  cfs_node_add_rate(c->node, rate);
  if (cfs_node_join(c->node, &start, err, sizeof err) != 0)
    return fail(c, CFSIM_CLIENT_ERUN, "%s", err);
  if (start.base_rate_hz % rate != 0)
    return fail(c, CFSIM_CLIENT_EINVAL, "rate %u Hz does not divide the base rate %u Hz", rate,
                start.base_rate_hz);
  if (cfs_node_ready(c->node, err, sizeof err) != 0) return fail(c, CFSIM_CLIENT_ERUN, "%s", err);
  c->base_rate_hz = start.base_rate_hz;
  c->period = start.base_rate_hz / rate;
  c->end_tick = start.end_tick;
  c->state_period = cfs_node_input_period(c->node, c->r_state);
  return 0;
}

cfsim_client *cfsim_client_open(const cfsim_client_config *cfg, char *err, size_t errlen) {
  cfsim_client *c = calloc(1, sizeof *c);
  if (!c) {
    snprintf(err, errlen, "out of memory");
    return NULL;
  }
  cfsim_client_config none = {0};
  if (!cfg) cfg = &none;
  snprintf(c->name, sizeof c->name, "%s", cfg->name ? cfg->name : DEFAULT_NAME);
  int rc = 0;
  if (cfg->run_dir) {
    snprintf(c->run_dir, sizeof c->run_dir, "%s", cfg->run_dir);
    if (!cfg->join && mkdir(c->run_dir, 0755) != 0 && errno != EEXIST)
      rc = fail(c, CFSIM_CLIENT_ELAUNCH, "%s: %s", c->run_dir, strerror(errno));
  } else if (cfg->join) {
    rc = fail(c, CFSIM_CLIENT_EINVAL, "join needs the run directory");
  } else {
    const char *tmp = getenv("TMPDIR");
    snprintf(c->run_dir, sizeof c->run_dir, "%s/cfsim-client.XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
    if (!mkdtemp(c->run_dir))
      rc = fail(c, CFSIM_CLIENT_ELAUNCH, "mkdtemp: %s", strerror(errno));
    else
      c->own_dir = 1;
  }
  if (rc == 0 && !cfg->join) rc = launch(c, cfg);
  if (rc == 0) rc = join_run(c, cfg);
  if (rc != 0) {
    snprintf(err, errlen, "%s", c->err);
    cfsim_client_close(c, NULL, 0);
    return NULL;
  }
  return c;
}

/* ---- stepping ----------------------------------------------------------------------------- */

void cfsim_observe_state(const cfsim_State *s, cfsim_observation *o) {
  memcpy(o->pos_m, s->pos_m, sizeof o->pos_m);
  memcpy(o->quat_xyzw, s->quat_xyzw, sizeof o->quat_xyzw);
  memcpy(o->rpy_deg, s->rpy_deg, sizeof o->rpy_deg);
  memcpy(o->vel_ms, s->vel_ms, sizeof o->vel_ms);
  memcpy(o->omega_rads, s->omega_rads, sizeof o->omega_rads);
}

cfsim_action_port cfsim_action_port_of(int level) {
  return level == CFS_ACTION_MOTORS ? (cfsim_action_port){"motor_command", "Motors"}
                                    : (cfsim_action_port){"setpoint", "Setpoint"};
}

int cfsim_sample_of_action(int level, const cfsim_action *a, uint32_t vehicle, int64_t tick,
                           cfsim_action_sample *out, char *why, size_t whylen) {
  memset(out, 0, sizeof *out);
  const cfs_type_info *type = cfs_type_find(cfsim_action_port_of(level).type);
  if (level == CFS_ACTION_MOTORS) {
    cfsim_Motors *m = &out->motors;
    m->vehicle = vehicle;
    m->tick = tick;
    memcpy(m->pwm, a->motor_pwm, sizeof m->pwm);
    if (cfs_sample_check(type, m, why, whylen) == 0) return 0;
    /* name the field as the caller knows it */
    char field[200];
    snprintf(field, sizeof field, "%s", why);
    if (strncmp(field, "pwm", 3) == 0) snprintf(why, whylen, "motor_%s", field);
    return -1;
  }
  cfsim_Setpoint *sp = &out->setpoint;
  *sp = (cfsim_Setpoint){vehicle, tick, {0}, a->thrust_pwm, {0}};
  /* rates: the controller reads Setpoint.rpy_deg as body rates (cfs_action_level) */
  memcpy(sp->rpy_deg, level == CFS_ACTION_RATES ? a->rate_dps : a->rpy_deg, sizeof sp->rpy_deg);
  memcpy(sp->target_pos_m, a->target_pos_m, sizeof sp->target_pos_m);
  if (cfs_sample_check(type, sp, why, whylen) == 0) return 0;
  if (level == CFS_ACTION_RATES && strncmp(why, "rpy_deg", 7) == 0) {
    char field[200];
    snprintf(field, sizeof field, "%s", why + 7);
    snprintf(why, whylen, "rate_dps%s", field);
  }
  return -1;
}

/* The object's state at tick (every vehicle), once the grant allows it. */
static int read_states(cfsim_client *c, int64_t tick, cfsim_observation *obs) {
  char err[1024];
  int g = cfs_node_await_grant(c->node, tick, err, sizeof err);
  if (g != 0) return fail(c, CFSIM_CLIENT_ERUN, "%s", g == 1 ? "the run stopped" : err);
  int64_t stamp = cfs_expected_stamp(tick, c->state_period);
  for (int v = 0; v < c->n_vehicles; v++) {
    if (cfs_node_read(c->node, c->r_state, (uint32_t)v, stamp, &c->states[v], err, sizeof err) != 0)
      return fail(c, CFSIM_CLIENT_ERUN, "%s", err);
    if (obs) cfsim_observe_state(&c->states[v], &obs[v]);
  }
  c->tick = tick;
  c->have_obs = 1;
  c->done = tick + c->period > c->end_tick;
  return 0;
}

/* End the episode after the last tick stepped and go through the reset with everyone. */
static int change_episode(cfsim_client *c, const cfsim_reset_options *o, int finish) {
  char err[1024];
  cfs_episode e;
  memset(&e, 0, sizeof e);
  e.episode = c->episode + 1;
  e.end_tick = c->have_obs ? c->tick - 1 : -1;
  e.finish = finish;
  e.seed = (uint64_t)c->run.seed;
  if (o) {
    if (o->n_settings < 0 || (o->n_settings > 0 && !o->settings))
      return fail(c, CFSIM_CLIENT_EINVAL, "reset: n_settings = %d without settings", o->n_settings);
    e.seed = o->seed;
    for (int i = 0; i < o->n_settings; i++)
      if (!o->settings[i] || cfs_episode_add_setting(&e, o->settings[i], err, sizeof err) != 0)
        return fail(c, CFSIM_CLIENT_EINVAL, "reset: %s", o->settings[i] ? err : "NULL setting");
  }
  if (e.seed > (uint64_t)INT64_MAX)
    return fail(c, CFSIM_CLIENT_EINVAL, "reset: seed %llu is too large (at most 2^63 - 1)",
                (unsigned long long)e.seed);
  /* refuse a bad setting here, with the reason, rather than have the time-master abort */
  if (cfs_registry_check_episode(&c->sc, &e, NULL, err, sizeof err) != 0)
    return fail(c, CFSIM_CLIENT_EINVAL, "reset: %s", err);

  if (cfs_node_request_episode(c->node, &e, err, sizeof err) != 0 ||
      cfs_node_await_reset(c->node, err, sizeof err) != 0)
    return fail(c, CFSIM_CLIENT_ERUN, "%s", err);
  int q = cfs_node_reset_quiesce(c->node, err, sizeof err);
  if (q == 1) return finish ? 0 : fail(c, CFSIM_CLIENT_ERUN, "the run stopped during a reset");
  if (q != 0) return fail(c, CFSIM_CLIENT_ERUN, "%s", err);
  if (cfs_node_reset_done(c->node, err, sizeof err) != 0)
    return fail(c, CFSIM_CLIENT_ERUN, "%s", err);
  c->episode = e.episode;
  c->have_obs = 0;
  return 0;
}

int cfsim_client_reset(cfsim_client *c, const cfsim_reset_options *options, cfsim_observation *obs,
                       double *time_s) {
  if (!c || !obs) return CFSIM_CLIENT_EINVAL;
  /* episode 0 as started needs no reset: nothing has been stepped */
  int fresh = c->episode == 0 && !c->have_obs && !options;
  if (!fresh) {
    int rc = change_episode(c, options, 0);
    if (rc != 0) return rc;
  }
  int rc = read_states(c, 0, obs);
  if (rc == 0 && time_s) *time_s = 0;
  return rc;
}

int cfsim_client_step(cfsim_client *c, const cfsim_action *actions, cfsim_observation *obs,
                      double *time_s, int *done) {
  if (!c || !actions || !obs) return CFSIM_CLIENT_EINVAL;
  if (!c->have_obs) return fail(c, CFSIM_CLIENT_ESTATE, "step before reset");
  if (c->done)
    return fail(c, CFSIM_CLIENT_ESTATE,
                "episode %u is over (it reached the scenario's %.3f s): call reset", c->episode,
                (double)c->end_tick / c->base_rate_hz);
  char err[1024], why[200];
  /* check every action before sending any: a refused step leaves the run untouched */
  for (int v = 0; v < c->n_vehicles; v++)
    if (cfsim_sample_of_action(c->action_level, &actions[v], (uint32_t)v, c->tick, &c->samples[v],
                               why, sizeof why) != 0)
      return fail(c, CFSIM_CLIENT_EINVAL, "action for vehicle %d: %s (nothing sent)", v, why);
  for (int v = 0; v < c->n_vehicles; v++)
    if (cfs_node_write(c->node, c->w_action, &c->samples[v], err, sizeof err) != 0)
      return fail(c, CFSIM_CLIENT_ERUN, "%s", err);
  if (cfs_node_flush(c->node, c->w_action, err, sizeof err) != 0 ||
      cfs_node_progress(c->node, c->tick, err, sizeof err) != 0)
    return fail(c, CFSIM_CLIENT_ERUN, "%s", err);
  int rc = read_states(c, c->tick + c->period, obs);
  if (rc != 0) return rc;
  if (time_s) *time_s = (double)c->tick / c->base_rate_hz;
  if (done) *done = c->done;
  return 0;
}

static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw) {
  (void)st, (void)flag, (void)ftw;
  return remove(path) == 0 || errno == ENOENT ? 0 : -1;
}

int cfsim_client_close(cfsim_client *c, char *err, size_t errlen) {
  if (!c) return 0;
  int rc = 0;
  if (c->node && !cfs_node_aborted(c->node, NULL, 0)) rc = change_episode(c, NULL, 1);
  cfs_node_destroy(c->node);
  c->node = NULL;
  if (c->launcher > 0) {
    /* the time-master has stopped the run: the launcher ends with its processes */
    double deadline = cfs_now_s() + (rc == 0 ? 10.0 : 2.0);
    int status = 0, sent = 0;
    for (;;) {
      pid_t w = waitpid(c->launcher, &status, WNOHANG);
      if (w == c->launcher || w < 0) break;
      if (cfs_now_s() > deadline) {
        kill(c->launcher, sent ? SIGKILL : SIGTERM); /* it stops the run's processes */
        sent++;
        deadline = cfs_now_s() + 3.0;
      }
      usleep(5000);
    }
    if (rc == 0 && WIFEXITED(status) && WEXITSTATUS(status) != 0) {
      char tail[600];
      launcher_tail(c, tail, sizeof tail);
      rc = fail(c, CFSIM_CLIENT_ERUN, "cfsim-launch exited with status %d: %s", WEXITSTATUS(status),
                tail);
    }
  }
  /* nothing of a run in a directory of our own stays behind, whatever happened */
  if (c->own_dir && nftw(c->run_dir, remove_entry, 16, FTW_DEPTH | FTW_PHYS) != 0 && rc == 0)
    rc = fail(c, CFSIM_CLIENT_ERUN, "cannot remove %s: %s", c->run_dir, strerror(errno));
  if (rc != 0 && err) snprintf(err, errlen, "%s", c->err);
  if (c->have_sc) cfs_scenario_free(&c->sc);
  free(c->states);
  free(c->samples);
  free(c);
  return rc;
}
