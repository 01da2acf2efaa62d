/* libcfsim-client: fly a cfsim object from your own program, one step at a time.
 *
 * The client is the run's agnostic participant (it takes the place of the trajectory client):
 * each step it sends the object input (desired attitude and thrust, per vehicle) and gets the
 * object output at the next client tick (position, orientation, velocity, body rates). It takes
 * part in the lockstep like any participant, so a training loop is deterministic and runs as
 * fast as the simulation allows. reset() starts a new episode (same processes, ticks from 0,
 * a new seed and optionally new parameters); the log marks every episode.
 *
 *   cfsim_client *c = cfsim_client_open(&cfg, err, sizeof err);
 *   cfsim_client_reset(c, NULL, obs, &t);
 *   while (!done) cfsim_client_step(c, actions, obs, &t, &done);
 *   cfsim_client_close(c, err, sizeof err);
 *
 * Every function returns 0 or a negative CFSIM_CLIENT_E* code, with the message in
 * cfsim_client_error(); nothing exits the process. The scenario must name the client as an
 * external participant ("clients: [policy:external]", see services/scenarios/policy/). */
#ifndef CFSIM_CLIENT_H
#define CFSIM_CLIENT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* the library exports only these functions */
#define CFSIM_CLIENT_API __attribute__((visibility("default")))

enum {
  CFSIM_CLIENT_OK = 0,
  CFSIM_CLIENT_EINVAL = -1,  /* bad argument or action (NaN, out of range): nothing was sent */
  CFSIM_CLIENT_ESTATE = -2,  /* wrong call for the state (step after the episode ended, ...) */
  CFSIM_CLIENT_ERUN = -3,    /* the run failed: aborted, timed out, a process died */
  CFSIM_CLIENT_ELAUNCH = -4, /* the run's processes could not be started or joined */
};

typedef struct {
  const char *scenario;    /* built-in name or YAML file; default "policy/hover" */
  const char *const *sets; /* n_sets "key=value" overrides for the whole run */
  int n_sets;
  const char *run_dir; /* the run's files (log, scenario, config); default: a new directory in
                          $TMPDIR or /tmp, removed by cfsim_client_close (also after a failure) */
  const char *bin_dir; /* cfsim programs; default $CFSIM_BIN, else this build's bin/ */
  const char *name;    /* the external participant's name; default "policy" */
  uint32_t rate_hz;    /* client step rate; default 48 (the paper's client rate) */
  int join;            /* 1: join a run started elsewhere in run_dir (no launch) */
} cfsim_client_config;

typedef struct {
  double pos_m[3];      /* world frame, z up */
  double quat_xyzw[4];  /* body to world */
  double rpy_deg[3];    /* roll, pitch (nose up +), yaw */
  double vel_ms[3];     /* world frame */
  double omega_rads[3]; /* world frame */
} cfsim_observation;

/* One vehicle's action. Which fields count is the scenario's run.action (the action level):
 *   attitude (default): rpy_deg and thrust_pwm
 *   rates:  rate_dps and thrust_pwm (the controller's rate loop; the attitude loop is yours)
 *   motors: motor_pwm (the four motor commands; the controller's loops are bypassed)
 * target_pos_m is logged at the attitude and rates levels. Fields of other levels are ignored.
 * Units and ranges per level and profile: clients/python/cfsim/tasks.py (and the README). */
typedef struct {
  double rpy_deg[3];      /* attitude: desired roll, pitch, yaw, deg, within +-180 */
  double thrust_pwm;      /* attitude, rates: 0..65535 */
  double target_pos_m[3]; /* logged only: where the policy is going (0 if you do not care) */
  double rate_dps[3];     /* rates: desired roll, pitch, yaw rate, deg/s, within +-180 */
  double motor_pwm[4];    /* motors: M1..M4, PWM counts 0..65535 */
} cfsim_action;

typedef struct {
  uint64_t seed;               /* run.seed of the new episode */
  const char *const *settings; /* "physics.mass=0.03", "run.start_z=0.8", ... */
  int n_settings;
} cfsim_reset_options;

typedef struct cfsim_client cfsim_client;

/* Starts the run (or joins it) and registers. NULL on failure with the reason in err. */
CFSIM_CLIENT_API cfsim_client *cfsim_client_open(const cfsim_client_config *cfg, char *err,
                                                 size_t errlen);

CFSIM_CLIENT_API int cfsim_client_vehicles(const cfsim_client *c);
CFSIM_CLIENT_API double cfsim_client_dt(const cfsim_client *c); /* seconds per step */
CFSIM_CLIENT_API uint32_t cfsim_client_episode(const cfsim_client *c);
CFSIM_CLIENT_API const char *cfsim_client_run_dir(const cfsim_client *c);

/* Starts an episode and returns its first observation (one per vehicle) at time 0. The first
 * call without options returns episode 0 as started; every other call ends the current
 * episode and starts the next (options NULL: the same seed and settings as episode 0). */
CFSIM_CLIENT_API int cfsim_client_reset(cfsim_client *c, const cfsim_reset_options *options,
                                        cfsim_observation *obs, double *time_s);

/* Sends one action per vehicle and returns the observation one step later. *done is 1 when the
 * episode has reached the scenario's length (call reset to go on). */
CFSIM_CLIENT_API int cfsim_client_step(cfsim_client *c, const cfsim_action *actions,
                                       cfsim_observation *obs, double *time_s, int *done);

CFSIM_CLIENT_API const char *cfsim_client_error(const cfsim_client *c);

/* Ends the run after the last step (the log is closed as completed) and stops its processes.
 * Returns 0, or an error code with the message in err (may be NULL); c is freed either way. */
CFSIM_CLIENT_API int cfsim_client_close(cfsim_client *c, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
