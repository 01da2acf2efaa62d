/* gw_task: what the gateway and the device share about the participant they stand for: the
 * shape of its tasks' ports on the wire, samples <-> float64 values, the task list and the
 * parameters a hello carries, and the checks a device makes of a hello. No DDS entities. */
#ifndef GW_TASK_H
#define GW_TASK_H

#include "cfs_participant.h"
#include "cfs_services.h"
#include "cfs_types.h"
#include "gw_wire.h"

/* The ports of one task as the wire sees them. */
typedef struct {
  int n_in, n_out;
  const cfs_type_info *in_type[CFS_MAX_TASK_PORTS], *out_type[CFS_MAX_TASK_PORTS];
  int in_values[CFS_MAX_TASK_PORTS], out_values[CFS_MAX_TASK_PORTS]; /* float64 per sample */
  int out_initial[CFS_MAX_TASK_PORTS]; /* 1: `initial` fills it (offset_periods > 0) */
} gw_task_shape;

/* Shapes of every task of p; -1 with err for an unknown type or one too wide for the wire. */
int gw_task_shapes(const cfs_participant *p, gw_task_shape *shapes, char *err, size_t errlen);

/* float64 values of a sample of type t (its data fields, in IDL order). */
int gw_sample_values(const cfs_type_info *t);
/* n_vehicles samples (structs of type t) <-> their values, vehicle-major. */
void gw_samples_pack(const cfs_type_info *t, const void *samples, int n_vehicles, double *values);
void gw_samples_unpack(const cfs_type_info *t, const double *values, int n_vehicles, void *samples);

/* The hello's task list: names, rates, port types of p. */
void gw_task_describe(const cfs_participant *p, gw_wire_msg *hello);
/* 0 if the hello's tasks are p's; else -1 with why naming the first difference. */
int gw_task_compare(const cfs_participant *p, const gw_wire_msg *hello, char *why, size_t whylen);

/* The hello's parameters: every parameter of svc's tables and every run parameter that
 * affects results, resolved from sc, as text. */
int gw_service_params(const cfs_service *svc, const cfs_scenario *sc, gw_wire_msg *hello, char *err,
                      size_t errlen);
/* 0 if both lists hold the same keys with the same values; else -1 naming the first that
 * differs (mine: the device's own, theirs: the run's). */
int gw_params_compare(const gw_wire_msg *mine, const gw_wire_msg *theirs, char *why, size_t whylen);
/* A scenario holding exactly the hello's parameters (a device that adopts the run's). */
int gw_params_scenario(const gw_wire_msg *hello, cfs_scenario *sc, char *err, size_t errlen);

#endif
