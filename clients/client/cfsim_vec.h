/* cfsim_vec: many environments in one process, stepped together from C, no DDS.
 *
 * Each environment is one run of the scenario (one vehicle) with this program as its agnostic
 * participant, executed by the fused executor (services/runtime/cfs_fused.c): the same service
 * code, task order and selection rule as the distributed lockstep run, so an episode here is
 * bit for bit the episode the distributed run (cfsim_client.h) flies with the same seed,
 * settings and actions. Every environment has its own episode, seed, settings and clock, so
 * one can be reset while the others fly on.
 *
 *   cfsim_vec *v = cfsim_vec_open(&cfg, err, sizeof err);
 *   for (int i = 0; i < n; i++) cfsim_vec_reset(v, i, &options[i], &obs[i]);
 *   while (...) cfsim_vec_step(v, actions, NULL, obs, done);   // n actions in, n observations out
 *   cfsim_vec_close(v);
 *
 * Every function returns 0 or a negative CFSIM_CLIENT_E* code with the message in
 * cfsim_vec_error(). */
#ifndef CFSIM_VEC_H
#define CFSIM_VEC_H

#include "cfsim_client.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  const char *scenario;    /* built-in name or YAML file; default "policy/hover" */
  const char *const *sets; /* n_sets "key=value" overrides for every environment */
  int n_sets;
  int n_envs;       /* environments, 1..65536 */
  uint32_t rate_hz; /* step rate; default 48, as cfsim_client */
  int n_threads;    /* threads stepping the environments; 0 or 1: the caller's thread only */
  const char *name; /* the external participant's name; default "policy" */
} cfsim_vec_config;

typedef struct cfsim_vec cfsim_vec;

/* Builds every environment at episode 0 of the scenario (reset them before stepping).
 * NULL on failure with the reason in err. */
CFSIM_CLIENT_API cfsim_vec *cfsim_vec_open(const cfsim_vec_config *cfg, char *err, size_t errlen);

CFSIM_CLIENT_API int cfsim_vec_envs(const cfsim_vec *v);
CFSIM_CLIENT_API double cfsim_vec_dt(const cfsim_vec *v); /* seconds per step */
/* Steps of a whole episode: after this many steps an environment is done. */
CFSIM_CLIENT_API int64_t cfsim_vec_episode_steps(const cfsim_vec *v);
CFSIM_CLIENT_API uint32_t cfsim_vec_episode(const cfsim_vec *v, int env); /* resets so far */
/* Time of environment env's last observation, s (as cfsim_client_step's time_s). */
CFSIM_CLIENT_API double cfsim_vec_time(const cfsim_vec *v, int env);

/* Starts a new episode of environment env and returns its first observation. options NULL:
 * the scenario's own seed and settings (episode 0 as cfsim_client starts it); else the seed
 * and settings of the new episode, as cfsim_client_reset. */
CFSIM_CLIENT_API int cfsim_vec_reset(cfsim_vec *v, int env, const cfsim_reset_options *options,
                                     cfsim_observation *obs);

/* One step of every environment: actions[i] for environment i, then obs[i] is its observation
 * one step later and done[i] is 1 when its episode has reached the scenario's length.
 * skip (NULL or n_envs flags): environments with skip[i] != 0 are not stepped (obs[i] and
 * done[i] are left as they are). An environment that is done must be reset before it steps
 * again. Every action is checked before any environment steps. */
CFSIM_CLIENT_API int cfsim_vec_step(cfsim_vec *v, const cfsim_action *actions,
                                    const unsigned char *skip, cfsim_observation *obs, int *done);

CFSIM_CLIENT_API const char *cfsim_vec_error(const cfsim_vec *v);

/* ---- for tasks (the Python package's hover and tracking tasks) ---- */

/* Where a reference path is at t_s: the paper's shapes "lemniscate", "line", "triangle",
 * "rectangle" (the paper's trajectory client's set points, one per 1/48 s) and the firmware
 * profile's "hover", "helix", "figure_eight", "yaw_step" (their default parameters). 0, or
 * CFSIM_CLIENT_EINVAL for an unknown shape. */
CFSIM_CLIENT_API int cfsim_reference(const char *shape, double t_s, double pos_m[3]);

/* A side view (x-z plane) of a flight as width x height RGB bytes (row-major, 3 per pixel):
 * path_xyz (n points, m), the reference ref_xyz (n_ref points, may be 0), the target (may be
 * NULL) and the vehicle at its last point drawn at its pitch rpy_deg[1] (may be NULL). */
CFSIM_CLIENT_API int cfsim_render(const double *path_xyz, int n, const double *ref_xyz, int n_ref,
                                  const double target_m[3], const double rpy_deg[3], int width,
                                  int height, unsigned char *rgb);
CFSIM_CLIENT_API void cfsim_vec_close(cfsim_vec *v);

/* The position action level: n environments' position set points [x, y, z (m), yaw (deg)]
 * turned into attitude actions by the firmware's position and velocity PIDs (fw_position, the
 * cf2firmware profile's client, default gains) at rate_hz, on the observed state. The same
 * code for the distributed client and the vector environment, so both fly the same. Reset an
 * environment's PIDs at the start of each of its episodes. */
typedef struct cfsim_position cfsim_position;
CFSIM_CLIENT_API cfsim_position *cfsim_position_open(int n, double rate_hz, char *err,
                                                     size_t errlen);
CFSIM_CLIENT_API int cfsim_position_reset(cfsim_position *c, int env, const cfsim_observation *obs);
/* setpoints: 4 per environment; environments with skip[i] != 0 are left out (skip may be NULL) */
CFSIM_CLIENT_API int cfsim_position_act(cfsim_position *c, const double *setpoints,
                                        const cfsim_observation *obs, const unsigned char *skip,
                                        cfsim_action *out);
CFSIM_CLIENT_API void cfsim_position_close(cfsim_position *c);

#ifdef __cplusplus
}
#endif

#endif
