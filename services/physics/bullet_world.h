/* bullet_world: a C API over Bullet's btMultiBodyDynamicsWorld (double precision).
 *
 * Each body is a btMultiBody base with no links, as PyBullet builds a URDF base: diagonal inertia,
 * not fixed, never sleeping, Bullet's velocity damping and the gyroscopic term on. There are no
 * collision shapes and no ground: the paper's flights never touch anything.
 *
 * All vectors are world frame unless named _b (body frame). Quaternions are (x, y, z, w), body to
 * world, as PyBullet reports them. Functions returning int give 0 on success, -1 on a bad index or
 * argument. */
#ifndef BULLET_WORLD_H
#define BULLET_WORLD_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct bullet_world bullet_world;

typedef struct {
  double gravity[3]; /* m/s^2, (0, 0, -9.81) */
  double dt_s;       /* fixed step, 1/240 s */
} bullet_world_config;

typedef struct {
  double mass_kg;
  double inertia[3];      /* principal moments about body x, y, z, kg m^2 */
  double linear_damping;  /* c in Bullet's damping acceleration -c (1 + |v|) v; 0.04 */
  double angular_damping; /* same form on omega */
} bullet_body_config;

/* NULL if Bullet could not be set up (allocation failure or dt_s <= 0). */
bullet_world *bullet_world_create(const bullet_world_config *config);

void bullet_world_destroy(bullet_world *world);

/* Adds a body at rest at the origin with identity orientation; returns its index or -1. */
int bullet_world_add_body(bullet_world *world, const bullet_body_config *body);

int bullet_world_body_count(const bullet_world *world);

/* Sets the full state; quat_xyzw need not be normalised exactly (it is normalised here). */
int bullet_world_set_state(bullet_world *world, int index, const double pos[3],
                           const double quat_xyzw[4], const double vel[3], const double omega[3]);

/* Adds a body-frame force (through the centre of mass) and torque for the next step only. */
int bullet_world_apply_body_wrench(bullet_world *world, int index, const double force_b[3],
                                   const double torque_b[3]);

/* Advances every body by one fixed step; applied wrenches are cleared afterwards. */
int bullet_world_step(bullet_world *world);

int bullet_world_get_state(const bullet_world *world, int index, double pos[3], double quat_xyzw[4],
                           double vel[3], double omega[3]);

#ifdef __cplusplus
}
#endif

#endif
