/* fw_plant: the cf2-firmware profile's vehicle: N rigid bodies in one Bullet world (bullet_world.h)
 * driven by fw_motor's lagged thrust, with ground effect, stepped at fw_motor.rate_hz.
 *
 * Per step and vehicle: motor lag towards the static thrust of each duty, lift scaled by the
 * ground-effect gain at the current height, body wrench (fw_motor_body_wrench) applied, one
 * world step. No aerodynamic drag and no Bullet damping: the only non-gravitational force is the
 * rotors', so the accelerometer's truth is that force over the mass. Mass and inertia are the
 * fw_motor.airframe set. */
#ifndef FW_PLANT_H
#define FW_PLANT_H

#include "bullet_world.h"
#include "fw_imu.h"
#include "fw_motor.h"
#include "fw_params.h"

typedef struct {
  bullet_world *world;
  int n_vehicles;
  int *body;                     /* Bullet body index of each vehicle */
  fw_motor_state *motors;        /* per vehicle */
  double (*specific_force_b)[3]; /* m/s^2, of the wrench applied in the last step */
} fw_plant_data;

typedef struct {
  double position_m[3];  /* world */
  double velocity_ms[3]; /* world */
  double quat_xyzw[4];   /* body to world */
  double rpy_deg[3];     /* roll, legacy pitch (+ = nose up), yaw */
  double omega_world_rads[3];
  fw_imu_truth imu; /* body rate and specific force for fw_imu */
  double motor_thrust_n[FW_MOTORS];
} fw_plant_truth;

/* n_vehicles bodies at start_pos with start_yaw_deg (NULL = 0), see fw_plant_reset_vehicle.
 * NULL on failure (bad parameters or allocation). */
fw_plant_data *fw_plant_create(const fw_plant_params *p, int n_vehicles,
                               const double (*start_pos)[3], const double *start_yaw_deg);

void fw_plant_destroy(fw_plant_data *d);

/* Level at yaw_deg, at rest, at pos, with the motors already at hover thrust (m g / 4 each) so a
 * run can start in the air; the accelerometer truth is then 1 g up. 0, or -1 on a bad index. */
int fw_plant_reset_vehicle(const fw_plant_params *p, fw_plant_data *d, int vehicle,
                           const double pos[3], double yaw_deg);

int fw_plant_truth_get(const fw_plant_data *d, int vehicle, fw_plant_truth *out);

/* One step of every vehicle; duty[vehicle][motor] in 0..1. 0 on success. */
int fw_plant_step(const fw_plant_params *p, fw_plant_data *d, const double (*duty)[FW_MOTORS]);

#endif
