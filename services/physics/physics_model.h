/* physics_model: the paper's white-box rigid-body model of N Crazyflies in one Bullet world.
 *
 * physics_params is constant during a run; physics_data holds the Bullet world. Per 240 Hz tick:
 * read physics_state() of every vehicle, compute the PWMs, then physics_step() applies the rotor
 * forces (rotor.h) of each vehicle at its current state and advances the world by one step. */
#ifndef PHYSICS_MODEL_H
#define PHYSICS_MODEL_H

#include "bullet_world.h"
#include "cfs_param.h"
#include "rotor.h"

typedef struct {
  double mass_kg;
  /* PyBullet recomputes the inertia from the URDF's collision cylinder, proportional to the URDF
   * mass; these are the moments at inertia_ref_mass_kg and they scale linearly with mass_kg. */
  double inertia_ref_mass_kg;
  double ixx_ref, iyy_ref, izz_ref; /* kg m^2 at inertia_ref_mass_kg */
  double damping_linear;            /* Bullet multibody damping (see bullet_world.h) */
  double damping_angular;
  double gravity; /* m/s^2, acting along -z */
  double rate_hz; /* physics step rate */
  rotor_params rotor;
} physics_params;

extern const cfs_param_table physics_param_table;

void physics_params_default(physics_params *p);

/* The inertia actually simulated: the reference moments scaled by mass_kg / inertia_ref_mass_kg. */
void physics_inertia(const physics_params *p, double inertia[3]);

typedef struct {
  double pos[3];        /* m, world */
  double quat_xyzw[4];  /* body to world */
  double rpy_deg[3];    /* Crazyflie convention [roll, -pitch, yaw] (attitude_math.h) */
  double vel[3];        /* m/s, world */
  double omega_rads[3]; /* rad/s, world frame (what PyBullet reports and the gyro passes on) */
} physics_vehicle_state;

typedef struct {
  bullet_world *world;
  int n_vehicles;
  int *body; /* Bullet body index of each vehicle */
} physics_data;

/* Creates n_vehicles bodies at start_pos[i], level and at rest. NULL on failure. */
physics_data *physics_create(const physics_params *p, int n_vehicles, const double (*start_pos)[3]);

void physics_destroy(physics_data *d);

/* Puts one vehicle back at pos, level and at rest. 0 on success. */
int physics_reset_vehicle(physics_data *d, int vehicle, const double pos[3]);

/* 0 on success, -1 on a bad vehicle index. */
int physics_state(const physics_data *d, int vehicle, physics_vehicle_state *out);

/* Applies each vehicle's rotor force and torque for pwm[vehicle][motor] (0..65535) at its
 * current state, then advances the world by 1/rate_hz. 0 on success. */
int physics_step(const physics_params *p, physics_data *d, const double (*pwm)[ROTOR_COUNT]);

#endif
