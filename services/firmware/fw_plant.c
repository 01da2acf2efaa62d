#include "fw_plant.h"
#include "cfs_units.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "attitude_math.h"
#include "fw_ground_effect.h"

fw_plant_data *fw_plant_create(const fw_plant_params *p, int n_vehicles,
                               const double (*start_pos)[3], const double *start_yaw_deg) {
  const fw_airframe_params *af = fw_plant_airframe(p);
  if (n_vehicles <= 0 || !(p->rate_hz > 0.0) || !(af->mass_kg > 0.0)) return NULL;
  fw_plant_data *d = calloc(1, sizeof *d);
  if (!d) return NULL;
  d->body = calloc((size_t)n_vehicles, sizeof *d->body);
  d->motors = calloc((size_t)n_vehicles, sizeof *d->motors);
  d->specific_force_b = calloc((size_t)n_vehicles, sizeof *d->specific_force_b);
  const bullet_world_config world_config = {{0.0, 0.0, -p->gravity_ms2}, 1.0 / p->rate_hz};
  if (d->body && d->motors && d->specific_force_b) d->world = bullet_world_create(&world_config);
  if (!d->world) {
    fw_plant_destroy(d);
    return NULL;
  }
  bullet_body_config body = {af->mass_kg, {0, 0, 0}, 0.0, 0.0}; /* no damping: no drag model */
  memcpy(body.inertia, af->inertia_kgm2, sizeof body.inertia);
  for (int i = 0; i < n_vehicles; i++) {
    d->body[i] = bullet_world_add_body(d->world, &body);
    d->n_vehicles = i + 1;
    const double yaw = start_yaw_deg ? start_yaw_deg[i] : 0.0;
    if (d->body[i] < 0 || fw_plant_reset_vehicle(p, d, i, start_pos[i], yaw) != 0) {
      fw_plant_destroy(d);
      return NULL;
    }
  }
  return d;
}

void fw_plant_destroy(fw_plant_data *d) {
  if (!d) return;
  bullet_world_destroy(d->world);
  free(d->body);
  free(d->motors);
  free(d->specific_force_b);
  free(d);
}

int fw_plant_reset_vehicle(const fw_plant_params *p, fw_plant_data *d, int vehicle,
                           const double pos[3], double yaw_deg) {
  if (vehicle < 0 || vehicle >= d->n_vehicles) return -1;
  const fw_airframe_params *af = fw_plant_airframe(p);
  const double half = 0.5 * yaw_deg * CFS_DEG_TO_RAD;
  const double quat[4] = {0.0, 0.0, sin(half), cos(half)}, rest[3] = {0, 0, 0};
  if (bullet_world_set_state(d->world, d->body[vehicle], pos, quat, rest, rest) != 0) return -1;
  /* on the floor the motors are off; elsewhere at hover thrust, so a run can start in the air */
  const int on_floor = p->floor && pos[2] <= p->ground_effect.ground_height_m;
  fw_motor_reset(&d->motors[vehicle], on_floor ? 0.0 : af->mass_kg * p->gravity_ms2 / FW_MOTORS);
  d->specific_force_b[vehicle][0] = d->specific_force_b[vehicle][1] = 0.0;
  d->specific_force_b[vehicle][2] = p->gravity_ms2;
  return 0;
}

int fw_plant_truth_get(const fw_plant_data *d, int vehicle, fw_plant_truth *out) {
  if (vehicle < 0 || vehicle >= d->n_vehicles) return -1;
  if (bullet_world_get_state(d->world, d->body[vehicle], out->position_m, out->quat_xyzw,
                             out->velocity_ms, out->omega_world_rads) != 0)
    return -1;
  quat_to_crazyflie_deg(out->quat_xyzw, out->rpy_deg);
  /* omega_b = R^T omega_w */
  double r[3][3];
  quat_to_matrix(out->quat_xyzw, r);
  for (int i = 0; i < 3; i++) {
    out->imu.omega_body_rads[i] = r[0][i] * out->omega_world_rads[0] +
                                  r[1][i] * out->omega_world_rads[1] +
                                  r[2][i] * out->omega_world_rads[2];
    out->imu.specific_force_body_ms2[i] = d->specific_force_b[vehicle][i];
  }
  memcpy(out->motor_thrust_n, d->motors[vehicle].thrust_n, sizeof out->motor_thrust_n);
  return 0;
}

/* The floor: a vehicle that the step took below it is put back on it at rest, level at its yaw
 * (its legs stand it up; no bounce, no sliding), and its accelerometer's truth is the floor's
 * push, 1 g up. It lifts off once the rotors' lift exceeds its weight. */
static int floor_contact(const fw_plant_params *p, fw_plant_data *d) {
  const double ground = p->ground_effect.ground_height_m;
  for (int i = 0; i < d->n_vehicles; i++) {
    double pos[3], quat[4], vel[3], omega[3];
    if (bullet_world_get_state(d->world, d->body[i], pos, quat, vel, omega) != 0) return -1;
    if (pos[2] >= ground) continue;
    const double x = quat[0], y = quat[1], z = quat[2], w = quat[3];
    const double half = 0.5 * atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
    const double level[4] = {0.0, 0.0, sin(half), cos(half)}, rest[3] = {0, 0, 0};
    pos[2] = ground;
    if (bullet_world_set_state(d->world, d->body[i], pos, level, rest, rest) != 0) return -1;
    d->specific_force_b[i][0] = d->specific_force_b[i][1] = 0.0;
    d->specific_force_b[i][2] = p->gravity_ms2;
  }
  return 0;
}

int fw_plant_step(const fw_plant_params *p, fw_plant_data *d, const double (*duty)[FW_MOTORS]) {
  const fw_airframe_params *af = fw_plant_airframe(p);
  const double dt = 1.0 / p->rate_hz;
  for (int i = 0; i < d->n_vehicles; i++) {
    double pos[3], quat[4], vel[3], omega[3];
    if (bullet_world_get_state(d->world, d->body[i], pos, quat, vel, omega) != 0) return -1;
    fw_motor_step(&p->motor, &d->motors[i], duty[i], dt);
    const double gain = fw_ground_effect_gain(&p->ground_effect, pos[2]);
    double force_b[3], torque_b[3];
    fw_motor_body_wrench(&p->motor, d->motors[i].thrust_n, gain, force_b, torque_b);
    for (int k = 0; k < 3; k++)
      d->specific_force_b[i][k] = force_b[k] / af->mass_kg;
    if (bullet_world_apply_body_wrench(d->world, d->body[i], force_b, torque_b) != 0) return -1;
  }
  if (bullet_world_step(d->world) != 0) return -1;
  return p->floor ? floor_contact(p, d) : 0;
}
