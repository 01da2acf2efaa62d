/* The list of every parameter table (included once, by cfs_registry.c). Add a module's table
 * here when it gains one. */
#ifndef CFS_REGISTRY_TABLES_H
#define CFS_REGISTRY_TABLES_H

#include "cfs_param.h"
#include "cfs_run.h"

extern const cfs_param_table cfs_test_param_table;
extern const cfs_param_table physics_param_table;
extern const cfs_param_table controller_param_table;
extern const cfs_param_table sensors_param_table;
extern const cfs_param_table estimator_param_table;
extern const cfs_param_table trajectory_param_table;
extern const cfs_param_table kooi_ode_param_table;
extern const cfs_param_table fw_controller_param_table;
extern const cfs_param_table fw_mahony_param_table;
extern const cfs_param_table fw_sensors_param_table;
extern const cfs_param_table fw_motor_param_table;
extern const cfs_param_table fw_position_param_table;
extern const cfs_param_table fw_trajectory_param_table;
extern const cfs_param_table crtp_param_table;

static const cfs_param_table *const cfs_registry_all[] = {
    &cfs_run_param_table,       &physics_param_table,   &controller_param_table,
    &sensors_param_table,       &estimator_param_table, &trajectory_param_table,
    &kooi_ode_param_table,      &cfs_test_param_table,  &fw_controller_param_table,
    &fw_sensors_param_table,    &fw_motor_param_table,  &fw_position_param_table,
    &fw_trajectory_param_table, &crtp_param_table,      &fw_mahony_param_table,
};

#endif
