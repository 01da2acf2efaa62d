/* cfsim-client-replay: fly a scripted action sequence through libcfsim-client and print every
 * observation exactly (%.17g round-trips a double), for tests and as a small example of the C
 * API; clients/python/examples/replay.py does the same through the Python binding.
 *
 *   cfsim-client-replay [--scenario S] [--set k=v]...  [--run-dir D] [--rate HZ]
 *                       [--vec] < script
 *
 * --vec flies the script in the vector environment (cfsim_vec.h: in this process, no DDS)
 * instead of the distributed run; the output is the same, bit for bit.
 *
 * Script lines (vehicle 0 only; '#' starts a comment):
 *   reset [seed=N] [key=value]...   start an episode (no options: episode 0 as started)
 *   step A B C D                    one action: at run.action attitude (the default) roll,
 *                                   pitch, yaw (deg) and thrust (PWM); at rates the roll,
 *                                   pitch, yaw rates (deg/s) and thrust; at motors M1..M4 (PWM)
 * Output: one line per observation, "E K T x y z qx qy qz qw r p y vx vy vz wx wy wz"
 * (episode, step, time). Exit status 0, or 1 with the library's message on stderr. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfsim_client.h"
#include "cfsim_vec.h"
#include "cfs_version.h"

static void print_obs(unsigned episode, int step, double t, const cfsim_observation *o) {
  printf("%u %d %.17g", episode, step, t);
  const double *groups[] = {o->pos_m, o->quat_xyzw, o->rpy_deg, o->vel_ms, o->omega_rads};
  const int sizes[] = {3, 4, 3, 3, 3};
  for (int g = 0; g < 5; g++)
    for (int i = 0; i < sizes[g]; i++)
      printf(" %.17g", groups[g][i]);
  printf("\n");
}

/* One backend or the other: the distributed client or a vector environment of one. */
typedef struct {
  cfsim_client *c;
  cfsim_vec *v;
  unsigned episode;
  int resets;
} backend;

static int do_reset(backend *b, const cfsim_reset_options *o, cfsim_observation *obs, double *t) {
  if (b->c) return cfsim_client_reset(b->c, o, obs, t);
  /* the first reset without options is episode 0, as the client counts */
  int rc = cfsim_vec_reset(b->v, 0, o, obs);
  if (rc == 0 && (b->resets++ > 0 || o)) b->episode++;
  *t = 0;
  return rc;
}

static int do_step(backend *b, const cfsim_action *a, cfsim_observation *obs, double *t) {
  int done = 0;
  if (b->c) return cfsim_client_step(b->c, a, obs, t, &done);
  int rc = cfsim_vec_step(b->v, a, NULL, obs, &done);
  *t = cfsim_vec_time(b->v, 0);
  return rc;
}

static int close_backend(backend *b, char *err, size_t errlen) {
  if (b->c) return cfsim_client_close(b->c, err, errlen);
  cfsim_vec_close(b->v);
  return 0;
}

static void usage(FILE *out) {
  fprintf(out, "usage: cfsim-client-replay [--scenario S] [--set k=v]... [--run-dir D]"
               " [--rate HZ] [--vec] < script\n");
}

int main(int argc, char **argv) {
  int standard = cfs_version_standard_options(argc, argv, "cfsim-client-replay", usage);
  if (standard >= 0) return standard;
  cfsim_client_config cfg = {0};
  int vec = 0;
  const char *sets[64];
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--scenario") == 0 && i + 1 < argc) {
      cfg.scenario = argv[++i];
    } else if (strcmp(argv[i], "--set") == 0 && i + 1 < argc && cfg.n_sets < 64) {
      sets[cfg.n_sets++] = argv[++i];
    } else if (strcmp(argv[i], "--run-dir") == 0 && i + 1 < argc) {
      cfg.run_dir = argv[++i];
    } else if (strcmp(argv[i], "--rate") == 0 && i + 1 < argc) {
      cfg.rate_hz = (uint32_t)strtoul(argv[++i], NULL, 10);
    } else if (strcmp(argv[i], "--vec") == 0) {
      vec = 1;
    } else {
      usage(stderr);
      return 2;
    }
  }
  cfg.sets = sets;
  char err[1024];
  backend b = {NULL, NULL, 0, 0};
  if (vec) {
    cfsim_vec_config vc = {cfg.scenario, cfg.sets, cfg.n_sets, 1, cfg.rate_hz, 0, cfg.name};
    b.v = cfsim_vec_open(&vc, err, sizeof err);
  } else {
    b.c = cfsim_client_open(&cfg, err, sizeof err);
  }
  if (!b.c && !b.v) {
    fprintf(stderr, "cfsim-client-replay: %s\n", err);
    return 1;
  }
  cfsim_observation obs;
  char line[1024];
  int step = 0, rc = 0, lineno = 0;
  while (rc == 0 && fgets(line, sizeof line, stdin)) {
    lineno++;
    char *hash = strchr(line, '#');
    if (hash) *hash = '\0';
    char *save = NULL, *word = strtok_r(line, " \t\r\n", &save);
    if (!word) continue;
    double t = 0;
    if (strcmp(word, "reset") == 0) {
      cfsim_reset_options o = {0};
      const char *settings[32];
      int have = 0;
      while ((word = strtok_r(NULL, " \t\r\n", &save)) != NULL && o.n_settings < 32) {
        have = 1;
        if (strncmp(word, "seed=", 5) == 0)
          o.seed = strtoull(word + 5, NULL, 10);
        else
          settings[o.n_settings++] = word;
      }
      o.settings = settings;
      rc = do_reset(&b, have ? &o : NULL, &obs, &t);
      step = 0;
    } else if (strcmp(word, "step") == 0) {
      cfsim_action a;
      memset(&a, 0, sizeof a);
      double v[4];
      for (int i = 0; i < 4; i++) {
        word = strtok_r(NULL, " \t\r\n", &save);
        v[i] = word ? strtod(word, NULL) : 0;
      }
      /* every level's fields: the library reads those of the scenario's run.action */
      memcpy(a.rpy_deg, v, sizeof a.rpy_deg);
      memcpy(a.rate_dps, v, sizeof a.rate_dps);
      a.thrust_pwm = v[3];
      memcpy(a.motor_pwm, v, sizeof a.motor_pwm);
      rc = do_step(&b, &a, &obs, &t);
      step++;
    } else {
      fprintf(stderr, "cfsim-client-replay: line %d: unknown command '%s'\n", lineno, word);
      close_backend(&b, NULL, 0);
      return 2;
    }
    if (rc == 0) print_obs(b.c ? cfsim_client_episode(b.c) : b.episode, step, t, &obs);
  }
  if (rc != 0)
    fprintf(stderr, "cfsim-client-replay: line %d: %s\n", lineno,
            b.c ? cfsim_client_error(b.c) : cfsim_vec_error(b.v));
  fflush(stdout);
  int crc = close_backend(&b, err, sizeof err);
  if (crc != 0) fprintf(stderr, "cfsim-client-replay: close: %s\n", err);
  return rc == 0 && crc == 0 ? 0 : 1;
}
