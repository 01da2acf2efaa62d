/* cfs_service_registry: the one list of cfsim's services. Everything else that names the
 * services is derived from it: the objects' lineups and the run.replace.<role> keys
 * (cfs_run.c), each <role>_service with its table list (a file the build writes per line, which
 * the gateway sends to a device), cfs_service_find (cfs_services.c), the list of every
 * parameter table (cfs_registry.c), the libraries and programs the build links and installs
 * (services/runtime/CMakeLists.txt, sdk/CMakeLists.txt read this file), and the roles
 * tests/security/test_policy.c checks.
 *
 * One line per service:
 *   X(role, objects, replaceable, (create under paper2022, create under cf2firmware), tables...)
 * - role: its name; its program is cfsim-<role>, its libraries cfsim_<role>_service (the adapter)
 *   and its model libraries (cfsim_model_library).
 * - objects: CFS_IN_WHITEBOX and/or CFS_IN_ODE, the objects whose lineup it belongs to (in
 *   this file's order), or CFS_IN_NONE for a client a scenario names under `clients:`.
 * - replaceable or fixed: whether run.replace.<role> may run another program in its place.
 * - create per profile: functions of the service's adapter (cfs_service_create_fn) that build
 *   its participant; the same function twice when the profile makes no difference to it.
 * - tables: the parameter tables its participant reads (named without their _param_table),
 *   all of them, in every profile: a table missing here is refused as unknown in every
 *   scenario, and a device behind the gateway receives exactly these.
 * Plain data and macros: no symbol is referenced unless a file expands the list for it. */
#ifndef CFS_SERVICE_REGISTRY_H
#define CFS_SERVICE_REGISTRY_H

#define CFS_IN_NONE 0u
#define CFS_IN_WHITEBOX 1u
#define CFS_IN_ODE 2u

/* clang-format off */
#define CFS_SERVICE_REGISTRY(X)                                                                    \
  X(physics,    CFS_IN_WHITEBOX, replaceable, (physics_service_create, fw_physics_create),         \
    physics, fw_motor)                                                                             \
  X(controller, CFS_IN_WHITEBOX, replaceable, (controller_service_create, fw_controller_create),   \
    controller, fw_controller, fw_position, fw_motor, fw_sensors)                                  \
  X(sensors,    CFS_IN_WHITEBOX, replaceable, (sensors_service_create, fw_sensors_create),         \
    sensors, fw_sensors, fw_motor)                                                                 \
  X(estimator,  CFS_IN_WHITEBOX, replaceable, (estimator_service_create, fw_estimator_create),     \
    estimator, fw_controller, fw_mahony, fw_sensors)                                               \
  X(odemodel,   CFS_IN_ODE,      replaceable,                                                      \
    (odemodel_service_create, odemodel_service_create), kooi_ode)                                  \
  X(trajectory, CFS_IN_NONE,     replaceable,                                                      \
    (trajectory_service_create, trajectory_service_create), trajectory, fw_position, fw_trajectory) \
  X(mocap,      CFS_IN_NONE,     replaceable, (mocap_service_create, mocap_service_create), mocap)
/* clang-format on */

/* CFS_IF_REPLACEABLE(flag, x...): x for a replaceable service, nothing for a fixed one. */
#define CFS_IF_REPLACEABLE(flag, ...) CFS_IF_REPLACEABLE_##flag(__VA_ARGS__)
#define CFS_IF_REPLACEABLE_replaceable(...) __VA_ARGS__
#define CFS_IF_REPLACEABLE_fixed(...)

/* CFS_EACH(f, a, b, ...): f(a) f(b) ..., for up to 8 arguments (a service's tables). */
#define CFS_EACH(f, ...)                                                                           \
  CFS_EACH_PICK_(__VA_ARGS__, CFS_EACH_8_, CFS_EACH_7_, CFS_EACH_6_, CFS_EACH_5_, CFS_EACH_4_,     \
                 CFS_EACH_3_, CFS_EACH_2_, CFS_EACH_1_, )                                          \
  (f, __VA_ARGS__)
#define CFS_EACH_PICK_(_1, _2, _3, _4, _5, _6, _7, _8, which, ...) which
#define CFS_EACH_1_(f, a) f(a)
#define CFS_EACH_2_(f, a, ...) f(a) CFS_EACH_1_(f, __VA_ARGS__)
#define CFS_EACH_3_(f, a, ...) f(a) CFS_EACH_2_(f, __VA_ARGS__)
#define CFS_EACH_4_(f, a, ...) f(a) CFS_EACH_3_(f, __VA_ARGS__)
#define CFS_EACH_5_(f, a, ...) f(a) CFS_EACH_4_(f, __VA_ARGS__)
#define CFS_EACH_6_(f, a, ...) f(a) CFS_EACH_5_(f, __VA_ARGS__)
#define CFS_EACH_7_(f, a, ...) f(a) CFS_EACH_6_(f, __VA_ARGS__)
#define CFS_EACH_8_(f, a, ...) f(a) CFS_EACH_7_(f, __VA_ARGS__)

/* For a list's expansion of the tables: the declaration and the address of table <section>. */
#define CFS_TABLE_DECLARE(section) extern const cfs_param_table section##_param_table;
#define CFS_TABLE_ADDRESS(section) &section##_param_table,

#endif
