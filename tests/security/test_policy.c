/* The --secure permissions table (qos/secure/policy.txt) against the services' task
 * declarations: for every built-in scenario (and the variants the validation runs), each
 * service's declared outputs must be exactly what its role may publish (nobody else may write
 * a topic), its inputs must be among what it may subscribe, and the recorder must be allowed to
 * read every topic any service writes. A service that gains a port without a policy change
 * fails here, not at run time. */
#include <dirent.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "cfs_build.h"
#include "cfs_participant.h"
#include "cfs_run.h"
#include "cfs_scenario.h"
#include "cfs_services.h"

#define MAX_ROLES 32
#define MAX_TOPICS 32

typedef struct {
  int n;
  char name[MAX_TOPICS][64];
} topic_set;

typedef struct {
  char role[32];
  topic_set pub, sub;    /* from the policy */
  topic_set wrote, read; /* seen in the services' declarations */
  int seen;              /* the role ran as a service in some scenario */
} policy_role;

typedef struct {
  int n;
  policy_role r[MAX_ROLES];
} policy;

static int set_has(const topic_set *s, const char *t) {
  for (int i = 0; i < s->n; i++)
    if (strcmp(s->name[i], t) == 0) return 1;
  return 0;
}

static void set_add(topic_set *s, const char *t) {
  if (set_has(s, t)) return;
  assert_true(s->n < MAX_TOPICS);
  snprintf(s->name[s->n++], sizeof s->name[0], "%s", t);
}

static void parse_list(topic_set *s, char *list) {
  if (strcmp(list, "-") == 0) return;
  char *save = NULL;
  for (char *t = strtok_r(list, ",", &save); t; t = strtok_r(NULL, ",", &save))
    set_add(s, t);
}

static void policy_load(policy *p) {
  char path[1024], line[1024];
  snprintf(path, sizeof path, "%s/qos/secure/policy.txt", CFS_SOURCE_DIR);
  FILE *f = fopen(path, "r");
  assert_non_null(f);
  memset(p, 0, sizeof *p);
  while (fgets(line, sizeof line, f)) {
    char *hash = strchr(line, '#');
    if (hash) *hash = '\0';
    char role[64], pub[512], sub[512];
    if (sscanf(line, "%63s %511s %511s", role, pub, sub) != 3) continue;
    assert_true(p->n < MAX_ROLES);
    policy_role *r = &p->r[p->n++];
    snprintf(r->role, sizeof r->role, "%s", role);
    parse_list(&r->pub, pub);
    parse_list(&r->sub, sub);
  }
  fclose(f);
}

static policy_role *policy_find(policy *p, const char *role) {
  for (int i = 0; i < p->n; i++)
    if (strcmp(p->r[i].role, role) == 0) return &p->r[i];
  return NULL;
}

/* Every service of the scenario's lineup (with extra --set overrides): record its ports. */
static void scan_scenario(policy *p, const char *name, const char *const *sets) {
  cfs_scenario sc;
  cfs_run_params run;
  cfs_lineup lineup;
  char err[1024];
  if (cfs_scenario_load(&sc, name, err, sizeof err) != 0) fail_msg("%s: %s", name, err);
  for (int i = 0; sets && sets[i]; i++)
    if (cfs_scenario_set(&sc, sets[i], err, sizeof err) != 0) fail_msg("%s: %s", name, err);
  if (cfs_run_params_load(&sc, &run, err, sizeof err) != 0 ||
      cfs_lineup_build(&sc, &run, &lineup, err, sizeof err) != 0)
    fail_msg("%s: %s", name, err);
  for (int i = 0; i < lineup.n; i++) {
    const cfs_service *svc = cfs_service_find(lineup.e[i].role);
    if (!svc || strcmp(lineup.e[i].role, "recorder") == 0) continue; /* a client program */
    policy_role *r = policy_find(p, lineup.e[i].role);
    if (!r) fail_msg("%s: role '%s' has no line in qos/secure/policy.txt", name, lineup.e[i].role);
    cfs_participant part;
    memset(&part, 0, sizeof part);
    snprintf(part.name, sizeof part.name, "%s", lineup.e[i].name);
    snprintf(part.role, sizeof part.role, "%s", lineup.e[i].role);
    if (svc->create(&part, &sc, &run, err, sizeof err) != 0) fail_msg("%s: %s", name, err);
    r->seen = 1;
    for (int t = 0; t < part.n_tasks; t++) {
      for (int k = 0; k < part.tasks[t].n_out; k++)
        set_add(&r->wrote, part.tasks[t].out[k].topic);
      for (int k = 0; k < part.tasks[t].n_in; k++)
        set_add(&r->read, part.tasks[t].in[k].topic);
    }
    cfs_participant_destroy(&part);
  }
  cfs_scenario_free(&sc);
}

static void policy_matches_declarations(void **state) {
  (void)state;
  policy p;
  policy_load(&p);
  char dir[1024];
  snprintf(dir, sizeof dir, "%s/services/scenarios", CFS_SOURCE_DIR);
  DIR *groups = opendir(dir);
  assert_non_null(groups);
  int scanned = 0;
  for (struct dirent *g; (g = readdir(groups));) {
    if (g->d_name[0] == '.') continue;
    char sub[1300];
    snprintf(sub, sizeof sub, "%s/%s", dir, g->d_name);
    DIR *files = opendir(sub);
    if (!files) continue;
    for (struct dirent *f; (f = readdir(files));) {
      size_t len = strlen(f->d_name);
      if (len < 6 || strcmp(f->d_name + len - 5, ".yaml") != 0) continue;
      char name[600];
      snprintf(name, sizeof name, "%s/%.*s", g->d_name, (int)(len - 5), f->d_name);
      scan_scenario(&p, name, NULL);
      scanned++;
    }
    closedir(files);
  }
  closedir(groups);
  assert_true(scanned >= 10);
  /* the variants the validation and the tests run */
  static const char *const ode[] = {"object=ode", NULL};
  static const char *const truth[] = {"controller.attitude_source=truth", NULL};
  scan_scenario(&p, "paper/line", ode);
  scan_scenario(&p, "paper/line", truth);
  /* the action levels a policy client may choose (run.action): motors reach the controller on
   * motor_command */
  static const char *const rates[] = {"run.action=rates", NULL};
  static const char *const motors[] = {"run.action=motors", NULL};
  scan_scenario(&p, "policy/hover", rates);
  scan_scenario(&p, "policy/hover", motors);

  policy_role *rec = policy_find(&p, "recorder");
  assert_non_null(rec);
  for (int i = 0; i < p.n; i++) {
    policy_role *r = &p.r[i];
    if (!r->seen) continue;
    for (int k = 0; k < r->wrote.n; k++) {
      if (!set_has(&r->pub, r->wrote.name[k]))
        fail_msg("role %s writes '%s' but policy.txt does not let it publish it", r->role,
                 r->wrote.name[k]);
      if (!set_has(&rec->sub, r->wrote.name[k]))
        fail_msg("the recorder may not read '%s' (written by %s)", r->wrote.name[k], r->role);
    }
    for (int k = 0; k < r->pub.n; k++)
      if (!set_has(&r->wrote, r->pub.name[k]))
        fail_msg("policy.txt lets %s publish '%s', which no declaration of it writes", r->role,
                 r->pub.name[k]);
    for (int k = 0; k < r->read.n; k++)
      if (!set_has(&r->sub, r->read.name[k]))
        fail_msg("role %s reads '%s' but policy.txt does not let it subscribe", r->role,
                 r->read.name[k]);
  }
  /* every service of the registry (cfs_service_registry.h) has its policy line and was seen */
  size_t n_services;
  const cfs_service *const *services = cfs_services_all(&n_services);
  assert_true(n_services >= 6);
  for (size_t i = 0; i < n_services; i++) {
    policy_role *r = policy_find(&p, services[i]->role);
    if (!r) fail_msg("service '%s' has no line in qos/secure/policy.txt", services[i]->role);
    if (!r->seen) fail_msg("no built-in scenario runs the %s service", services[i]->role);
  }
  /* only the agnostic client (the trajectory client or a policy through libcfsim-client)
   * writes setpoints; only an object (physics, the ODE model, a Crazyflie) writes state */
  for (int i = 0; i < p.n; i++) {
    const char *role = p.r[i].role;
    if (set_has(&p.r[i].pub, "setpoint"))
      assert_true(strcmp(role, "trajectory") == 0 || strcmp(role, "policy") == 0);
    if (set_has(&p.r[i].pub, "state"))
      assert_true(strcmp(role, "physics") == 0 || strcmp(role, "odemodel") == 0 ||
                  strcmp(role, "crazyflie") == 0);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(policy_matches_declarations)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
