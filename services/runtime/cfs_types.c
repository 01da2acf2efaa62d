#include "cfs_types.h"

#include <string.h>

#include <math.h>
#include <stdio.h>

/* Field, and the range every value must lie in (the README's topic table documents them). */
#define F(st, field, lo, hi)                                                                       \
  { #field, offsetof(st, field), (int)(sizeof(((st *)0)->field) / sizeof(double)), lo, hi }

static const cfs_field_desc state_fields[] = {
    F(cfsim_State, pos_m, -1e4, 1e4),      F(cfsim_State, quat_xyzw, -1.000001, 1.000001),
    F(cfsim_State, rpy_deg, -360, 360),    F(cfsim_State, vel_ms, -1e3, 1e3),
    F(cfsim_State, omega_rads, -1e4, 1e4),
};
static const cfs_field_desc imu_fields[] = {F(cfsim_Imu, acc_ms2, -1e4, 1e4),
                                            F(cfsim_Imu, gyro_rads, -1e4, 1e4)};
static const cfs_field_desc attitude_fields[] = {F(cfsim_Attitude, rpy_deg, -360, 360)};
/* attitude set points within +-180 deg (an absolute yaw set point, cf2firmware), thrust within
 * the PWM range */
static const cfs_field_desc setpoint_fields[] = {F(cfsim_Setpoint, rpy_deg, -180, 180),
                                                 F(cfsim_Setpoint, thrust_pwm, 0, 65535),
                                                 F(cfsim_Setpoint, target_pos_m, -1e4, 1e4)};
static const cfs_field_desc motors_fields[] = {F(cfsim_Motors, pwm, 0, 65535)};
static const cfs_field_desc scalar_fields[] = {F(cfsim_Scalar, value, -1e300, 1e300)};

#define T(type, fields)                                                                            \
  {                                                                                                \
#type, &cfsim_##type##_desc, sizeof(cfsim_##type), offsetof(cfsim_##type, vehicle),            \
        offsetof(cfsim_##type, tick), fields, (int)(sizeof fields / sizeof fields[0])              \
  }

static const cfs_type_info types[] = {
    T(State, state_fields),       T(Imu, imu_fields),       T(Attitude, attitude_fields),
    T(Setpoint, setpoint_fields), T(Motors, motors_fields), T(Scalar, scalar_fields),
};

const cfs_type_info *cfs_type_find(const char *name) {
  for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
    if (strcmp(types[i].name, name) == 0) return &types[i];
  return NULL;
}

const cfs_type_info *cfs_types_all(int *n) {
  *n = (int)(sizeof types / sizeof types[0]);
  return types;
}

int cfs_sample_count_invalid(const cfs_type_info *t, const void *sample, char *why, size_t whylen) {
  int bad = 0;
  for (int f = 0; f < t->n_fields; f++) {
    const cfs_field_desc *d = &t->fields[f];
    const double *v = (const double *)((const char *)sample + d->offset);
    for (int k = 0; k < d->count; k++) {
      int finite = isfinite(v[k]);
      if (finite && v[k] >= d->min && v[k] <= d->max) continue;
      if (bad++ > 0) continue; /* the first is described, all are counted */
      if (!finite)
        snprintf(why, whylen, "%s[%d] = %g is not a finite number", d->name, k, v[k]);
      else
        snprintf(why, whylen, "%s[%d] = %g outside [%g, %g]", d->name, k, v[k], d->min, d->max);
    }
  }
  return bad;
}

int cfs_sample_check(const cfs_type_info *t, const void *sample, char *why, size_t whylen) {
  return cfs_sample_count_invalid(t, sample, why, whylen) ? -1 : 0;
}
