/* fdds_role: the built-in trajectory service (clients/trajectory) as a plain C library for a
 * client on another DDS vendor. It loads the scenario exactly as cfs_service_main does, builds
 * the same participant and steps the same task, so an external client computes bit for bit what
 * cfsim-trajectory computes. No DDS here: the caller moves samples between its own DDS types
 * and these plain structs (the fields of cfsim::State and cfsim::Setpoint, idl/cfsim.idl). */
#ifndef FDDS_ROLE_H
#define FDDS_ROLE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  double pos_m[3], quat_xyzw[4], rpy_deg[3], vel_ms[3], omega_rads[3];
} fdds_state;

typedef struct {
  double rpy_deg[3], thrust_pwm, target_pos_m[3];
} fdds_setpoint;

/* What the participant declares and what the run asks of it. */
typedef struct {
  char name[64], role[32];
  uint32_t rate_hz;       /* its one task's rate */
  int n_vehicles;         /* vehicles 0..n-1 */
  uint64_t config_digest; /* of the resolved scenario, compared with Start's */
  uint64_t type_hash;     /* of idl/cfsim.idl, compared by the time-master */
  const char *build_version;
  double lease_s;         /* writer liveliness lease */
  double start_timeout_s; /* registration and matching deadline */
  double wait_timeout_s;  /* longest wait for a grant or an input */
} fdds_role_info;

typedef struct fdds_role fdds_role;

/* Scenario (name or file), --set assignments, participant name. NULL with err on bad input,
 * e.g. a profile whose trajectory task reads more than the state topic. */
fdds_role *fdds_trajectory_create(const char *scenario, const char *const *sets, int n_sets,
                                  const char *name, fdds_role_info *info, char *err, size_t errlen);
void fdds_role_destroy(fdds_role *r);

/* One step at base tick `tick`; period_ticks is the task's own period (its step index is
 * tick / period_ticks). n_vehicles states in, n_vehicles set points out. Returns 0, or -1 with
 * err. */
int fdds_role_step(fdds_role *r, int64_t tick, int64_t period_ticks, const fdds_state *in,
                   fdds_setpoint *out, char *err, size_t errlen);

/* The lockstep rule (cfs_sched.h): the stamp a consumer at tick t reads from a producer of
 * period P. */
int64_t fdds_expected_stamp(int64_t tick, int64_t producer_period);

#ifdef __cplusplus
}
#endif

#endif
