/* cfs_services: the services of cfsim (cfs_service_registry.h) and small helpers their
 * adapters share. Each service's adapter lives beside its model (services/<role>/
 * <role>_service.c, defining the create functions its registry line names) and its executable
 * is a one-line main linking that service alone; the programs that host several (the fused
 * runner, the gateway, fakecf) link cfsim_services, all of them. */
#ifndef CFS_SERVICES_H
#define CFS_SERVICES_H

#include <stdio.h>

#include "cfs_participant.h"
#include "cfs_service_registry.h"

/* What builds a service's participant under one profile (cfs_service.create's signature). */
typedef int cfs_service_create_fn(cfs_participant *p, const cfs_scenario *sc,
                                  const cfs_run_params *run, char *err, size_t errlen);

/* CFS_SERVICE_DEFINE(a registry line): defines const cfs_service <role>_service from the line:
 * its role, its tables (counted by the compiler) and a create that calls the run's profile's.
 * The build expands it for each line of the registry in a file of its own, compiled into that
 * service's adapter library (services/runtime/CMakeLists.txt); a test can for a line of its own. */
#define CFS_SERVICE_DEFINE(role, objects, flag, creates, ...)                                      \
  CFS_EACH(CFS_TABLE_DECLARE, __VA_ARGS__)                                                         \
  CFS_SERVICE_DECLARE_CREATES_ creates;                                                            \
  static const cfs_param_table *const role##_tables[] = {                                          \
      CFS_EACH(CFS_TABLE_ADDRESS, __VA_ARGS__)};                                                   \
  static cfs_service_create_fn *const role##_creates[] = {CFS_SERVICE_CREATES_ creates};           \
  static int role##_create_for_profile(cfs_participant *p, const cfs_scenario *sc,                 \
                                       const cfs_run_params *run, char *err, size_t errlen) {      \
    if (run->profile < 0 ||                                                                        \
        (size_t)run->profile >= sizeof role##_creates / sizeof role##_creates[0]) {                \
      snprintf(err, errlen, "%s: no participant for profile %d", #role, run->profile);             \
      return -1;                                                                                   \
    }                                                                                              \
    return role##_creates[run->profile](p, sc, run, err, errlen);                                  \
  }                                                                                                \
  const cfs_service role##_service = {#role, role##_tables,                                        \
                                      sizeof role##_tables / sizeof role##_tables[0],              \
                                      role##_create_for_profile};
#define CFS_SERVICE_DECLARE_CREATES_(paper2022, cf2firmware)                                       \
  cfs_service_create_fn paper2022, cf2firmware
#define CFS_SERVICE_CREATES_(paper2022, cf2firmware)                                               \
  [CFS_PROFILE_PAPER2022] = paper2022, [CFS_PROFILE_CF2FIRMWARE] = cf2firmware

#define CFS_SERVICE_EXTERN_(role, ...) extern const cfs_service role##_service;
CFS_SERVICE_REGISTRY(CFS_SERVICE_EXTERN_)
#undef CFS_SERVICE_EXTERN_

/* The service for a role, or NULL. */
const cfs_service *cfs_service_find(const char *role);
/* Every service of the registry, in its order; *n their count. */
const cfs_service *const *cfs_services_all(size_t *n);

static inline int cfs_service_oom(char *err, size_t errlen) {
  snprintf(err, errlen, "out of memory");
  return -1;
}

/* A task rate from a parameter: a whole number of Hz, 1..100000. */
static inline int cfs_service_rate(double hz, const char *key, uint32_t *out, char *err,
                                   size_t errlen) {
  if (!(hz >= 1 && hz <= 100000) || hz != (double)(uint32_t)hz) {
    snprintf(err, errlen, "%s = %g: a rate must be a whole number of Hz in 1..100000", key, hz);
    return -1;
  }
  *out = (uint32_t)hz;
  return 0;
}

/* Offset of a vehicle's start and path from vehicle 0's: v * run.spacing_m in y (swarms). */
static inline double cfs_service_offset_y(const cfs_run_params *run, int vehicle) {
  return (double)vehicle * run->spacing_m;
}

/* Start position of a vehicle: run.start_* plus its offset. */
static inline void cfs_service_start_position(const cfs_run_params *run, int vehicle,
                                              double pos[3]) {
  pos[0] = run->start_x;
  pos[1] = run->start_y + cfs_service_offset_y(run, vehicle);
  pos[2] = run->start_z;
}

#endif
