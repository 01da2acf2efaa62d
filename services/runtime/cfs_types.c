#include "cfs_types.h"

#include <string.h>

#define F(st, field) {#field, offsetof(st, field), (int)(sizeof(((st *)0)->field) / sizeof(double))}

static const cfs_field_desc state_fields[] = {
    F(cfsim_State, pos_m),  F(cfsim_State, quat_xyzw),  F(cfsim_State, rpy_deg),
    F(cfsim_State, vel_ms), F(cfsim_State, omega_rads),
};
static const cfs_field_desc imu_fields[] = {F(cfsim_Imu, acc_ms2), F(cfsim_Imu, gyro_rads)};
static const cfs_field_desc attitude_fields[] = {F(cfsim_Attitude, rpy_deg)};
static const cfs_field_desc setpoint_fields[] = {
    F(cfsim_Setpoint, rpy_deg), F(cfsim_Setpoint, thrust_pwm), F(cfsim_Setpoint, target_pos_m)};
static const cfs_field_desc motors_fields[] = {F(cfsim_Motors, pwm)};
static const cfs_field_desc scalar_fields[] = {F(cfsim_Scalar, value)};

#define T(type, fields)                                                                           \
  {#type,                  &cfsim_##type##_desc,                                                  \
   sizeof(cfsim_##type),   offsetof(cfsim_##type, vehicle),                                       \
   offsetof(cfsim_##type, tick), fields, (int)(sizeof fields / sizeof fields[0])}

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
