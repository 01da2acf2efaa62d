/* cfsim_vec: many environments in one process (see cfsim_vec.h).
 *
 * An environment is the lineup of one run built in-process: the object's services (the same
 * create functions the service executables call) plus the external participant, which here is
 * a task of this library at the client rate reading `state` and writing `setpoint`, as the
 * distributed client does over DDS. The fused executor's piecewise stepping stops just before
 * that task: then the state it reads is the observation, and the next step hands it the
 * action and runs on to the next stop. A reset builds the participants again from the
 * episode's scenario, as every service does on a distributed reset. */
#define _DEFAULT_SOURCE
#include "cfsim_vec.h"

#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfs_episode.h"
#include "cfs_fused.h"
#include "cfs_registry.h"
#include "cfs_run.h"
#include "cfs_sched.h"
#include "cfs_services.h"
#include "cfsim_client_internal.h"

#define DEFAULT_SCENARIO "policy/hover"
#define DEFAULT_NAME "policy"
#define DEFAULT_RATE_HZ 48
#define MAX_ENVS 65536
#define MAX_THREADS 64

typedef struct {
  cfsim_action_sample action; /* the action of the coming step, as a sample */
  size_t size;                /* of the sample at the run's action level */
} policy_self;

typedef struct {
  cfs_participant parts[CFS_MAX_LINEUP];
  int n_parts;
  cfs_fused_sim *sim;
  int policy_task; /* the sim's index of the external participant's task */
  policy_self policy;
  int64_t tick; /* of the last observation */
  int done, ready;
  uint32_t episode;
  char err[512];
} env;

struct cfsim_vec;
typedef struct {
  struct cfsim_vec *v;
  int k, n; /* worker k of n */
} worker_arg;

struct cfsim_vec {
  cfs_scenario sc; /* the scenario with the config's sets */
  int have_sc;
  cfs_lineup lineup;
  char name[64];
  int policy_entry; /* lineup index of the external participant */
  uint64_t seed;    /* run.seed of the scenario: the seed of a reset without options */
  int action_level; /* run.action: what the actions become (cfsim_sample_of_action) */
  uint32_t rate_hz, base_rate_hz, row_rate_hz;
  int64_t period, end_tick;
  int n_envs;
  env *envs;
  /* stepping threads: each takes a contiguous share of the environments */
  int n_threads;
  pthread_t threads[MAX_THREADS];
  worker_arg worker_args[MAX_THREADS];
  pthread_mutex_t mu;
  pthread_cond_t go, finished;
  uint64_t generation; /* one per step */
  int pending;         /* workers still stepping this generation */
  int stop;
  const cfsim_action *actions;
  const unsigned char *skip;
  cfsim_observation *obs;
  int *done;
  char err[1024];
};

static int fail(cfsim_vec *v, int code, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int fail(cfsim_vec *v, int code, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(v->err, sizeof v->err, fmt, ap);
  va_end(ap);
  return code;
}

const char *cfsim_vec_error(const cfsim_vec *v) {
  return v ? v->err : "no vector environment";
}
int cfsim_vec_envs(const cfsim_vec *v) {
  return v->n_envs;
}
double cfsim_vec_dt(const cfsim_vec *v) {
  return (double)v->period / v->base_rate_hz;
}
int64_t cfsim_vec_episode_steps(const cfsim_vec *v) {
  return v->end_tick / v->period;
}
double cfsim_vec_time(const cfsim_vec *v, int i) {
  return i >= 0 && i < v->n_envs ? (double)v->envs[i].tick / v->base_rate_hz : 0;
}
uint32_t cfsim_vec_episode(const cfsim_vec *v, int i) {
  return i >= 0 && i < v->n_envs ? v->envs[i].episode : 0;
}

/* ---- the external participant's task ------------------------------------------------------ */

static int policy_step(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                       char *err, size_t errlen) {
  (void)ctx, (void)in, (void)err, (void)errlen;
  const policy_self *p = self;
  memcpy(out[0], &p->action, p->size);
  return 0;
}

static void policy_participant(cfs_participant *p, const char *name, uint32_t rate_hz,
                               int action_level, policy_self *self) {
  const cfsim_action_port port = cfsim_action_port_of(action_level);
  self->size = action_level == CFS_ACTION_MOTORS ? sizeof(cfsim_Motors) : sizeof(cfsim_Setpoint);
  memset(p, 0, sizeof *p);
  snprintf(p->name, sizeof p->name, "%s", name);
  snprintf(p->role, sizeof p->role, "%s", name);
  p->self = self; /* owned by the env, no destroy */
  p->n_tasks = 1;
  p->tasks[0] = (cfs_task){.name = "policy",
                           .rate_hz = rate_hz,
                           .n_in = 1,
                           .in = {{"state", "State", 0}},
                           .n_out = 1,
                           .out = {{port.topic, port.type, 0}},
                           .step = policy_step};
}

/* ---- building an environment's episode ------------------------------------------------------ */

static void env_free(env *e) {
  cfs_fused_sim_destroy(e->sim);
  e->sim = NULL;
  for (int i = e->n_parts - 1; i >= 0; i--)
    cfs_participant_destroy(&e->parts[i]);
  e->n_parts = 0;
  e->ready = 0;
}

/* The participants of the lineup built from sc (the episode's scenario). */
static int env_parts(const cfsim_vec *v, env *e, const cfs_scenario *sc, char *err, size_t errlen) {
  cfs_run_params run;
  if (cfs_run_params_load(sc, &run, err, errlen) != 0) return -1;
  for (int i = 0; i < v->lineup.n; i++) {
    const cfs_lineup_entry *le = &v->lineup.e[i];
    if (strcmp(le->role, "recorder") == 0) continue;
    cfs_participant *p = &e->parts[e->n_parts];
    if (i == v->policy_entry) {
      policy_participant(p, le->name, v->rate_hz, v->action_level, &e->policy);
      e->n_parts++;
      continue;
    }
    memset(p, 0, sizeof *p);
    snprintf(p->name, sizeof p->name, "%s", le->name);
    snprintf(p->role, sizeof p->role, "%s", le->role);
    const cfs_service *svc = cfs_service_find(le->role);
    if (svc->create(p, sc, &run, err, errlen) != 0) {
      cfs_participant_destroy(p);
      return -1;
    }
    e->n_parts++;
  }
  return 0;
}

static int env_build(const cfsim_vec *v, env *e, const cfs_scenario *sc, char *err, size_t errlen) {
  if (env_parts(v, e, sc, err, errlen) != 0) return -1;
  e->sim = cfs_fused_sim_create(e->parts, e->n_parts, v->row_rate_hz, 1, err, errlen);
  if (!e->sim) return -1;
  for (int i = 0; i < e->n_parts; i++)
    if (e->parts[i].self == &e->policy)
      e->policy_task = cfs_fused_sim_task(e->sim, &e->parts[i], 0);
  return 0;
}

/* Runs env e on to its policy task at tick and returns the state that task reads. */
static int env_observe(env *e, int64_t tick, cfsim_observation *obs, int64_t end_tick,
                       int64_t period) {
  if (cfs_fused_sim_advance(e->sim, e->policy_task, tick, e->err, sizeof e->err) != 0) return -1;
  const cfsim_State *s = cfs_fused_sim_input(e->sim, e->policy_task, 0, tick);
  if (!s) {
    snprintf(e->err, sizeof e->err, "no state for the policy at tick %lld", (long long)tick);
    return -1;
  }
  cfsim_observe_state(s, obs);
  e->tick = tick;
  e->done = tick + period > end_tick;
  return 0;
}

int cfsim_vec_reset(cfsim_vec *v, int i, const cfsim_reset_options *o, cfsim_observation *obs) {
  if (!v || !obs) return CFSIM_CLIENT_EINVAL;
  if (i < 0 || i >= v->n_envs)
    return fail(v, CFSIM_CLIENT_EINVAL, "reset: environment %d: 0..%d", i, v->n_envs - 1);
  char err[1024];
  cfs_episode ep;
  memset(&ep, 0, sizeof ep);
  ep.episode = v->envs[i].episode + 1;
  ep.end_tick = -1;
  ep.seed = v->seed;
  if (o) {
    if (o->n_settings < 0 || (o->n_settings > 0 && !o->settings))
      return fail(v, CFSIM_CLIENT_EINVAL, "reset: n_settings = %d without settings", o->n_settings);
    ep.seed = o->seed;
    for (int k = 0; k < o->n_settings; k++)
      if (!o->settings[k] || cfs_episode_add_setting(&ep, o->settings[k], err, sizeof err) != 0)
        return fail(v, CFSIM_CLIENT_EINVAL, "reset: %s", o->settings[k] ? err : "NULL setting");
  }
  if (ep.seed > (uint64_t)INT64_MAX)
    return fail(v, CFSIM_CLIENT_EINVAL, "reset: seed %llu is too large (at most 2^63 - 1)",
                (unsigned long long)ep.seed);
  if (cfs_registry_check_episode(&v->sc, &ep, NULL, err, sizeof err) != 0)
    return fail(v, CFSIM_CLIENT_EINVAL, "reset: %s", err);
  cfs_scenario sc;
  if (cfs_episode_scenario(&v->sc, &ep, &sc, err, sizeof err) != 0)
    return fail(v, CFSIM_CLIENT_EINVAL, "reset: %s", err);
  env *e = &v->envs[i];
  env_free(e);
  int rc = env_build(v, e, &sc, err, sizeof err);
  cfs_scenario_free(&sc);
  if (rc != 0) {
    env_free(e);
    return fail(v, CFSIM_CLIENT_ERUN, "environment %d: %s", i, err);
  }
  if (env_observe(e, 0, obs, v->end_tick, v->period) != 0) {
    env_free(e);
    return fail(v, CFSIM_CLIENT_ERUN, "environment %d: %s", i, e->err);
  }
  e->episode = ep.episode;
  e->ready = 1;
  return 0;
}

/* ---- stepping ---------------------------------------------------------------------------------
 */

/* Steps environments [from, to) with the actions already checked into their policies. */
static int step_range(cfsim_vec *v, int from, int to) {
  int rc = 0;
  for (int i = from; i < to; i++) {
    if (v->skip && v->skip[i]) continue;
    env *e = &v->envs[i];
    if (env_observe(e, e->tick + v->period, &v->obs[i], v->end_tick, v->period) != 0) {
      e->ready = 0;
      rc = -1;
      continue;
    }
    v->done[i] = e->done;
  }
  return rc;
}

static void share(const cfsim_vec *v, int k, int n, int *from, int *to) {
  *from = (int)((long)v->n_envs * k / n);
  *to = (int)((long)v->n_envs * (k + 1) / n);
}

static void *worker(void *arg) {
  cfsim_vec *v = ((worker_arg *)arg)->v;
  int k = ((worker_arg *)arg)->k, from, to;
  share(v, k, ((worker_arg *)arg)->n, &from, &to);
  uint64_t seen = 0;
  for (;;) {
    pthread_mutex_lock(&v->mu);
    while (v->generation == seen && !v->stop)
      pthread_cond_wait(&v->go, &v->mu);
    seen = v->generation;
    int stop = v->stop;
    pthread_mutex_unlock(&v->mu);
    if (stop) return NULL;
    step_range(v, from, to);
    pthread_mutex_lock(&v->mu);
    if (--v->pending == 0) pthread_cond_signal(&v->finished);
    pthread_mutex_unlock(&v->mu);
  }
}

int cfsim_vec_step(cfsim_vec *v, const cfsim_action *actions, const unsigned char *skip,
                   cfsim_observation *obs, int *done) {
  if (!v || !actions || !obs || !done) return CFSIM_CLIENT_EINVAL;
  char why[200];
  /* check every action and state before any environment steps */
  for (int i = 0; i < v->n_envs; i++) {
    if (skip && skip[i]) continue;
    env *e = &v->envs[i];
    if (!e->ready)
      return fail(v, CFSIM_CLIENT_ESTATE, "environment %d: step before reset%s%s", i,
                  e->err[0] ? " (it failed: " : "", e->err[0] ? e->err : "");
    if (e->done)
      return fail(v, CFSIM_CLIENT_ESTATE,
                  "environment %d: episode %u is over (it reached the scenario's %.3f s): reset it",
                  i, e->episode, (double)v->end_tick / v->base_rate_hz);
    if (cfsim_sample_of_action(v->action_level, &actions[i], 0, e->tick, &e->policy.action, why,
                               sizeof why) != 0)
      return fail(v, CFSIM_CLIENT_EINVAL, "action for environment %d: %s (nothing stepped)", i,
                  why);
  }
  v->actions = actions;
  v->skip = skip;
  v->obs = obs;
  v->done = done;
  int rc;
  if (v->n_threads > 1) {
    pthread_mutex_lock(&v->mu);
    v->generation++;
    v->pending = v->n_threads - 1;
    pthread_cond_broadcast(&v->go);
    pthread_mutex_unlock(&v->mu);
    int from, to;
    share(v, 0, v->n_threads, &from, &to);
    rc = step_range(v, from, to);
    pthread_mutex_lock(&v->mu);
    while (v->pending > 0)
      pthread_cond_wait(&v->finished, &v->mu);
    pthread_mutex_unlock(&v->mu);
    for (int i = 0; i < v->n_envs && rc == 0; i++)
      if (!(skip && skip[i]) && !v->envs[i].ready) rc = -1;
  } else {
    rc = step_range(v, 0, v->n_envs);
  }
  if (rc != 0)
    for (int i = 0; i < v->n_envs; i++)
      if (!(skip && skip[i]) && !v->envs[i].ready)
        return fail(v, CFSIM_CLIENT_ERUN, "environment %d: %s", i, v->envs[i].err);
  return 0;
}

/* ---- open and close ------------------------------------------------------------------------- */

/* The base clock as the time-master computes it (cfs_plan: the LCM of every task rate, the
 * client rate and the row rate), from the participants of episode 0; the step period and
 * episode end. */
static int plan(cfsim_vec *v, const cfs_run_params *run) {
  env *probe = calloc(1, sizeof *probe);
  if (!probe) return fail(v, CFSIM_CLIENT_ERUN, "out of memory");
  char e[1024];
  int rc = 0;
  cfs_plan *p = calloc(1, sizeof *p);
  v->row_rate_hz = (uint32_t)run->row_rate_hz;
  if (!p) {
    rc = fail(v, CFSIM_CLIENT_ERUN, "out of memory");
  } else if (env_parts(v, probe, &v->sc, e, sizeof e) != 0 ||
             cfs_fused_plan(probe->parts, probe->n_parts, v->row_rate_hz, p, e, sizeof e) != 0) {
    rc = fail(v, CFSIM_CLIENT_EINVAL, "%s", e);
  } else {
    v->base_rate_hz = p->base_rate_hz;
  }
  free(p);
  env_free(probe);
  free(probe);
  if (rc != 0) return rc;
  v->period = v->base_rate_hz / v->rate_hz;
  v->end_tick = cfs_run_end_tick(run, v->base_rate_hz);
  v->seed = (uint64_t)run->seed;
  return 0;
}

static void stop_threads(cfsim_vec *v) {
  if (!v->n_threads) return;
  pthread_mutex_lock(&v->mu);
  v->stop = 1;
  pthread_cond_broadcast(&v->go);
  pthread_mutex_unlock(&v->mu);
  for (int k = 1; k < v->n_threads; k++)
    pthread_join(v->threads[k], NULL);
  pthread_cond_destroy(&v->finished);
  pthread_cond_destroy(&v->go);
  pthread_mutex_destroy(&v->mu);
  v->n_threads = 0;
}

static int start_threads(cfsim_vec *v, int n) {
  if (n > v->n_envs) n = v->n_envs;
  if (n < 2) return 0;
  if (pthread_mutex_init(&v->mu, NULL) != 0) return fail(v, CFSIM_CLIENT_ERUN, "mutex");
  if (pthread_cond_init(&v->go, NULL) != 0) {
    pthread_mutex_destroy(&v->mu);
    return fail(v, CFSIM_CLIENT_ERUN, "condition variable");
  }
  if (pthread_cond_init(&v->finished, NULL) != 0) {
    pthread_cond_destroy(&v->go);
    pthread_mutex_destroy(&v->mu);
    return fail(v, CFSIM_CLIENT_ERUN, "condition variable");
  }
  /* the shares are fixed before any worker starts */
  v->n_threads = n;
  for (int k = 1; k < n; k++) {
    v->worker_args[k] = (worker_arg){v, k, n};
    if (pthread_create(&v->threads[k], NULL, worker, &v->worker_args[k]) != 0) {
      v->n_threads = k; /* stop_threads joins the ones started */
      return fail(v, CFSIM_CLIENT_ERUN, "cannot start thread %d of %d", k, n);
    }
  }
  return 0;
}

cfsim_vec *cfsim_vec_open(const cfsim_vec_config *cfg, char *err, size_t errlen) {
  cfsim_vec *v = calloc(1, sizeof *v);
  if (!v) {
    snprintf(err, errlen, "out of memory");
    return NULL;
  }
  cfsim_vec_config none = {0};
  if (!cfg) cfg = &none;
  snprintf(v->name, sizeof v->name, "%s", cfg->name ? cfg->name : DEFAULT_NAME);
  v->rate_hz = cfg->rate_hz ? cfg->rate_hz : DEFAULT_RATE_HZ;
  v->n_envs = cfg->n_envs ? cfg->n_envs : 1;
  int rc = 0;
  char e[1024];
  cfs_run_params run;
  if (v->n_envs < 1 || v->n_envs > MAX_ENVS) {
    rc = fail(v, CFSIM_CLIENT_EINVAL, "n_envs = %d: 1..%d", cfg->n_envs, MAX_ENVS);
  } else if (cfg->n_threads < 0 || cfg->n_threads > MAX_THREADS) {
    rc = fail(v, CFSIM_CLIENT_EINVAL, "n_threads = %d: 0..%d", cfg->n_threads, MAX_THREADS);
  } else if (cfg->n_sets < 0 || (cfg->n_sets > 0 && !cfg->sets)) {
    rc = fail(v, CFSIM_CLIENT_EINVAL, "n_sets = %d without sets", cfg->n_sets);
  } else if (cfs_scenario_load(&v->sc, cfg->scenario ? cfg->scenario : DEFAULT_SCENARIO, e,
                               sizeof e) != 0) {
    rc = fail(v, CFSIM_CLIENT_EINVAL, "%s", e);
  } else {
    v->have_sc = 1;
    for (int i = 0; i < cfg->n_sets && rc == 0; i++)
      if (cfs_scenario_set(&v->sc, cfg->sets[i], e, sizeof e) != 0)
        rc = fail(v, CFSIM_CLIENT_EINVAL, "%s", e);
    if (rc == 0 && (cfs_registry_check(&v->sc, e, sizeof e) != 0 ||
                    cfs_run_params_load(&v->sc, &run, e, sizeof e) != 0 ||
                    cfs_lineup_build(&v->sc, &run, &v->lineup, e, sizeof e) != 0))
      rc = fail(v, CFSIM_CLIENT_EINVAL, "%s", e);
  }
  /* who takes part: services with an in-process implementation and us */
  v->policy_entry = -1;
  for (int i = 0; rc == 0 && i < v->lineup.n; i++) {
    const cfs_lineup_entry *le = &v->lineup.e[i];
    if (strcmp(le->role, "recorder") == 0) continue;
    if (strcmp(le->name, v->name) == 0 && cfs_lineup_external(le)) {
      v->policy_entry = i;
    } else if (!cfs_service_find(le->role) || strncmp(le->program, "cfsim-", 6) != 0 ||
               strcmp(le->program + 6, le->role) != 0) {
      rc = fail(v, CFSIM_CLIENT_EINVAL,
                "scenario '%s': participant '%s' (%s) has no in-process implementation; a "
                "vector environment runs only cfsim's own services (object whitebox or ode)",
                v->sc.name, le->name, le->program);
    }
  }
  if (rc == 0 && v->policy_entry < 0)
    rc = fail(v, CFSIM_CLIENT_EINVAL,
              "scenario '%s' has no external participant '%s' (clients: [%s:external])", v->sc.name,
              v->name, v->name);
  if (rc == 0 && run.vehicles != 1)
    rc = fail(v, CFSIM_CLIENT_EINVAL,
              "run.vehicles = %ld: a vector environment flies one vehicle per environment "
              "(n_envs of them)",
              run.vehicles);
  if (rc == 0 && run.realtime != 0)
    rc = fail(v, CFSIM_CLIENT_EINVAL,
              "run.realtime = %g: a vector environment runs as fast as it can (run.realtime=0)",
              run.realtime);
  if (rc == 0) v->action_level = run.action;
  if (rc == 0) rc = plan(v, &run);
  if (rc == 0 && !(v->envs = calloc((size_t)v->n_envs, sizeof *v->envs)))
    rc = fail(v, CFSIM_CLIENT_ERUN, "out of memory (%d environments)", v->n_envs);
  if (rc == 0 && cfg->n_threads > 1) rc = start_threads(v, cfg->n_threads);
  if (rc != 0) {
    snprintf(err, errlen, "%s", v->err);
    cfsim_vec_close(v);
    return NULL;
  }
  return v;
}

void cfsim_vec_close(cfsim_vec *v) {
  if (!v) return;
  stop_threads(v);
  for (int i = 0; v->envs && i < v->n_envs; i++)
    env_free(&v->envs[i]);
  free(v->envs);
  if (v->have_sc) cfs_scenario_free(&v->sc);
  free(v);
}
