/* cfs_services: the services of cfsim and small helpers their adapters share. Each service's
 * adapter lives beside its model (services/<role>/<role>_service.c) and its executable is a
 * one-line main; the fused runner links them all. */
#ifndef CFS_SERVICES_H
#define CFS_SERVICES_H

#include <stdio.h>

#include "cfs_participant.h"

extern const cfs_service physics_service;
extern const cfs_service controller_service;
extern const cfs_service sensors_service;
extern const cfs_service estimator_service;
extern const cfs_service odemodel_service;
extern const cfs_service trajectory_service;

/* The service for a role, or NULL. */
const cfs_service *cfs_service_find(const char *role);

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
