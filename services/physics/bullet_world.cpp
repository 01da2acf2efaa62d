// The project's only C++ file: a thin extern "C" shim over Bullet (double precision).
#include "bullet_world.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include <new>
#include <vector>

// The bodies have no collision shapes, so the world never makes a contact manifold or collision
// algorithm: small pools instead of Bullet's default 4096 each (a few MB cleared per world,
// which made building a world, at every start and episode reset, take tens of ms). Bullet
// allocates from the heap should a pool ever run out; nothing here changes a number it computes.
static btDefaultCollisionConstructionInfo small_pools() {
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = 16;
  info.m_defaultMaxCollisionAlgorithmPoolSize = 16;
  return info;
}

struct bullet_world {
  btDefaultCollisionConfiguration collision_config{small_pools()};
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  std::vector<btMultiBody *> bodies;
  double dt_s = 0.0;
};

static btMultiBody *body_at(const bullet_world *w, int index) {
  if (!w || index < 0 || index >= static_cast<int>(w->bodies.size())) return nullptr;
  return w->bodies[static_cast<size_t>(index)];
}

extern "C" bullet_world *bullet_world_create(const bullet_world_config *config) {
  if (!config || !(config->dt_s > 0.0)) return nullptr;
  bullet_world *w = new (std::nothrow) bullet_world;
  if (!w) return nullptr;
  w->dt_s = config->dt_s;
  w->world.setGravity(btVector3(config->gravity[0], config->gravity[1], config->gravity[2]));
  return w;
}

extern "C" void bullet_world_destroy(bullet_world *w) {
  if (!w) return;
  for (btMultiBody *body : w->bodies) {
    w->world.removeMultiBody(body);
    delete body;
  }
  delete w;
}

extern "C" int bullet_world_add_body(bullet_world *w, const bullet_body_config *c) {
  if (!w || !c || !(c->mass_kg > 0.0)) return -1;
  try {
    w->bodies.reserve(w->bodies.size() + 1); // may throw; nothing is owned yet
    const btVector3 inertia(c->inertia[0], c->inertia[1], c->inertia[2]);
    btMultiBody *body = new btMultiBody(0, c->mass_kg, inertia, false, false);
    body->setCanSleep(false);
    body->setLinearDamping(c->linear_damping);
    body->setAngularDamping(c->angular_damping);
    body->setUseGyroTerm(true);
    body->finalizeMultiDof();
    w->bodies.push_back(body);
    w->world.addMultiBody(body);
    return static_cast<int>(w->bodies.size()) - 1;
  } catch (...) {
    return -1;
  }
}

extern "C" int bullet_world_body_count(const bullet_world *w) {
  return w ? static_cast<int>(w->bodies.size()) : 0;
}

extern "C" int bullet_world_set_state(bullet_world *w, int index, const double pos[3],
                                      const double quat_xyzw[4], const double vel[3],
                                      const double omega[3]) {
  btMultiBody *body = body_at(w, index);
  if (!body) return -1;
  btQuaternion base_to_world(quat_xyzw[0], quat_xyzw[1], quat_xyzw[2], quat_xyzw[3]);
  if (base_to_world.length2() <= 0.0) return -1;
  base_to_world.normalize();
  body->setBasePos(btVector3(pos[0], pos[1], pos[2]));
  body->setWorldToBaseRot(base_to_world.inverse());
  body->setBaseVel(btVector3(vel[0], vel[1], vel[2]));
  body->setBaseOmega(btVector3(omega[0], omega[1], omega[2]));
  return 0;
}

extern "C" int bullet_world_apply_body_wrench(bullet_world *w, int index, const double force_b[3],
                                              const double torque_b[3]) {
  btMultiBody *body = body_at(w, index);
  if (!body) return -1;
  // getWorldToBaseRot() maps world to base; its inverse rotates body vectors into the world.
  const btMatrix3x3 base_to_world(body->getWorldToBaseRot().inverse());
  body->addBaseForce(base_to_world * btVector3(force_b[0], force_b[1], force_b[2]));
  body->addBaseTorque(base_to_world * btVector3(torque_b[0], torque_b[1], torque_b[2]));
  return 0;
}

extern "C" int bullet_world_step(bullet_world *w) {
  if (!w) return -1;
  // One fixed sub-step per call, exactly PyBullet's stepSimulation with numSubSteps = 1.
  const int steps = w->world.stepSimulation(w->dt_s, 1, w->dt_s);
  return steps == 1 ? 0 : -1;
}

extern "C" int bullet_world_get_state(const bullet_world *w, int index, double pos[3],
                                      double quat_xyzw[4], double vel[3], double omega[3]) {
  const btMultiBody *body = body_at(w, index);
  if (!body) return -1;
  const btVector3 &p = body->getBasePos();
  const btQuaternion q = body->getWorldToBaseRot().inverse();
  const btVector3 v = body->getBaseVel();
  const btVector3 o = body->getBaseOmega();
  for (int i = 0; i < 3; i++) {
    pos[i] = p[i];
    vel[i] = v[i];
    omega[i] = o[i];
  }
  quat_xyzw[0] = q.x();
  quat_xyzw[1] = q.y();
  quat_xyzw[2] = q.z();
  quat_xyzw[3] = q.w();
  return 0;
}
