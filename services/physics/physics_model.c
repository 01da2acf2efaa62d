#include "physics_model.h"

#include "attitude_math.h"

#include <stdlib.h>
#include <string.h>

static const char *const thrust_map_choices[] = {"factor", "offset", NULL};

#define P(field, key, def, range, help) CFS_PARAM_D(physics_params, field, key, def, range, help)
static const cfs_param_def physics_defs[] = {
    P(mass_kg, "physics.mass", 0.027, (0.001, 10), "vehicle mass, kg"),
    P(inertia_ref_mass_kg, "physics.inertia_ref_mass", 0.027, (0.001, 10),
      "mass at which the ixx/iyy/izz reference moments hold, kg"),
    P(ixx_ref, "physics.ixx_ref", 3.788325e-5, (1e-8, 1),
      "roll moment of inertia at inertia_ref_mass (PyBullet's collision-box value), kg m^2"),
    P(iyy_ref, "physics.iyy_ref", 3.788325e-5, (1e-8, 1),
      "pitch moment of inertia at inertia_ref_mass, kg m^2"),
    P(izz_ref, "physics.izz_ref", 7.1442e-5, (1e-8, 1),
      "yaw moment of inertia at inertia_ref_mass, kg m^2"),
    P(damping_linear, "physics.damping_linear", 0.04, (0, 1),
      "Bullet linear damping c: acceleration -c (1 + |v|) v, v in m/s"),
    P(damping_angular, "physics.damping_angular", 0.04, (0, 1),
      "Bullet angular damping c: angular acceleration -c (1 + |w|) w, w in rad/s"),
    P(gravity, "physics.gravity", 9.81, (0, 100), "gravitational acceleration along -z, m/s^2"),
    P(rate_hz, "physics.rate_hz", 240.0, (1, 10000), "physics step rate, Hz"),
    CFS_PARAM_E(physics_params, rotor.thrust_map, "physics.thrust_map", ROTOR_THRUST_FACTOR,
                thrust_map_choices,
                "thrust fit argument: factor (pwm_factor * PWM) or offset (PWM + pwm_offset)"),
    P(rotor.pwm_factor, "physics.pwm_factor", 1.03, (0.1, 10),
      "PWM factor of the factor map, dimensionless"),
    P(rotor.pwm_offset, "physics.pwm_offset", 1000.0, (-65535, 65535),
      "PWM offset of the offset map, PWM counts"),
    P(rotor.thrust_c2, "physics.thrust_c2", 2.130295e-11, (0, 1e-6),
      "thrust fit quadratic term, N/q^2"),
    P(rotor.thrust_c1, "physics.thrust_c1", 1.032633e-6, (-1e-3, 1e-3),
      "thrust fit linear term, N/q"),
    P(rotor.thrust_c0, "physics.thrust_c0", 5.484560e-4, (-0.1, 0.1), "thrust fit constant, N"),
    P(rotor.speed_c1, "physics.rotor_speed_c1", 0.04076521, (0, 1), "rotor speed per PWM, rad/s"),
    P(rotor.speed_c0, "physics.rotor_speed_c0", 380.8359, (0, 10000),
      "rotor speed at PWM 0, rad/s"),
    P(rotor.yaw_torque_c1, "physics.yaw_torque_c1", 0.005964552, (-1, 1),
      "yaw reaction torque per N of thrust, N m/N"),
    P(rotor.yaw_torque_c0, "physics.yaw_torque_c0", 1.563383e-5, (-0.01, 0.01),
      "yaw reaction torque offset, N m"),
    P(rotor.arm_m, "physics.arm", 0.028, (0.001, 1), "motor offset along body x and y, m"),
    P(rotor.drag_xy, "physics.drag_xy", 9.1785e-7, (0, 1e-3),
      "rotor drag along x and y per summed rotor speed, N/(m/s)/(rad/s)"),
    P(rotor.drag_z, "physics.drag_z", 10.311e-7, (0, 1e-3),
      "rotor drag along z per summed rotor speed, N/(m/s)/(rad/s)"),
};
#undef P

const cfs_param_table physics_param_table = {
    "physics", physics_defs, sizeof physics_defs / sizeof physics_defs[0], sizeof(physics_params)};

void physics_params_default(physics_params *p) {
  memset(p, 0, sizeof *p);
  cfs_params_default(&physics_param_table, p);
}

void physics_inertia(const physics_params *p, double inertia[3]) {
  const double scale = p->mass_kg / p->inertia_ref_mass_kg;
  inertia[0] = p->ixx_ref * scale;
  inertia[1] = p->iyy_ref * scale;
  inertia[2] = p->izz_ref * scale;
}

physics_data *physics_create(const physics_params *p, int n_vehicles,
                             const double (*start_pos)[3]) {
  if (n_vehicles <= 0 || !(p->rate_hz > 0.0) || !(p->inertia_ref_mass_kg > 0.0)) return NULL;
  physics_data *d = calloc(1, sizeof *d);
  if (!d) return NULL;
  d->body = calloc((size_t)n_vehicles, sizeof *d->body);
  const bullet_world_config world_config = {{0.0, 0.0, -p->gravity}, 1.0 / p->rate_hz};
  d->world = d->body ? bullet_world_create(&world_config) : NULL;
  if (!d->world) {
    physics_destroy(d);
    return NULL;
  }
  bullet_body_config body_config = {p->mass_kg, {0, 0, 0}, p->damping_linear, p->damping_angular};
  physics_inertia(p, body_config.inertia);
  for (int i = 0; i < n_vehicles; i++) {
    d->body[i] = bullet_world_add_body(d->world, &body_config);
    d->n_vehicles = i + 1;
    if (d->body[i] < 0 || physics_reset_vehicle(d, i, start_pos[i]) != 0) {
      physics_destroy(d);
      return NULL;
    }
  }
  return d;
}

void physics_destroy(physics_data *d) {
  if (!d) return;
  bullet_world_destroy(d->world);
  free(d->body);
  free(d);
}

int physics_reset_vehicle(physics_data *d, int vehicle, const double pos[3]) {
  if (vehicle < 0 || vehicle >= d->n_vehicles) return -1;
  static const double level[4] = {0, 0, 0, 1}, rest[3] = {0, 0, 0};
  return bullet_world_set_state(d->world, d->body[vehicle], pos, level, rest, rest);
}

int physics_state(const physics_data *d, int vehicle, physics_vehicle_state *out) {
  if (vehicle < 0 || vehicle >= d->n_vehicles) return -1;
  if (bullet_world_get_state(d->world, d->body[vehicle], out->pos, out->quat_xyzw, out->vel,
                             out->omega_rads) != 0)
    return -1;
  quat_to_crazyflie_deg(out->quat_xyzw, out->rpy_deg);
  return 0;
}

int physics_step(const physics_params *p, physics_data *d, const double (*pwm)[ROTOR_COUNT]) {
  for (int i = 0; i < d->n_vehicles; i++) {
    physics_vehicle_state s;
    double force_b[3], torque_b[3];
    if (physics_state(d, i, &s) != 0) return -1;
    rotor_body_wrench(&p->rotor, pwm[i], s.quat_xyzw, s.vel, force_b, torque_b);
    if (bullet_world_apply_body_wrench(d->world, d->body[i], force_b, torque_b) != 0) return -1;
  }
  return bullet_world_step(d->world);
}
