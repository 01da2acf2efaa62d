/* fw_params: every constant of the cf2-firmware profile, in five scenario sections:
 *   fw_controller  stabilizer rates, Mahony gains, attitude and rate PIDs, mixer
 *   fw_mahony      Mahony options (the firmware's fast inverse square root)
 *   fw_sensors     IMU noise, bias, quantisation and filters (fw_imu_params)
 *   fw_motor       the plant: motors, battery compensation, lag, ground effect, airframe
 *   fw_position    position and velocity PIDs (fw_position_params)
 *   fw_trajectory  built-in trajectories (fw_trajectory_params)
 * Defaults are the cf2 platform's (docs/model/cf2-firmware.md 6.2, 6.4, 7.4) unless a help text
 * says otherwise. */
#ifndef FW_PARAMS_H
#define FW_PARAMS_H

#include "cfs_param.h"
#include "fw_ground_effect.h"
#include "fw_imu.h"
#include "fw_mahony.h"
#include "fw_mixer.h"
#include "fw_motor.h"
#include "fw_pid.h"
#include "fw_position.h"
#include "fw_trajectory.h"

typedef struct {
  double main_rate_hz;      /* stabilizer loop, Hz (tick counter from 1) */
  double attitude_rate_hz;  /* attitude and rate PIDs, Hz */
  double estimator_rate_hz; /* Mahony update, Hz */
  fw_mahony_params mahony;
  fw_pid_gains attitude[3]; /* roll, legacy pitch, yaw angle PIDs: deg -> deg/s */
  fw_pid_gains rate[3];     /* roll, pitch, yaw rate PIDs: deg/s -> int16 command */
  double yaw_max_delta_deg; /* yaw-rate mode keeps yaw_d within this of yaw, deg; 0 = off */
  fw_mixer_params mixer;
} fw_controller_params;

/* Mass and inertia sets. */
typedef enum { FW_AIRFRAME_CF21 = 0, FW_AIRFRAME_CF20 = 1 } fw_airframe;

typedef struct {
  double mass_kg;
  double inertia_kgm2[3]; /* principal moments about body x, y, z */
} fw_airframe_params;

typedef struct {
  fw_motor_params motor;
  fw_ground_effect_params ground_effect;
  int airframe; /* fw_airframe: which set below the rigid body uses */
  fw_airframe_params cf21, cf20;
  double gravity_ms2; /* along -z */
  double rate_hz;     /* plant step rate (motor lag and rigid body), Hz */
  long floor;         /* 1: the ground (ground_effect.ground_height_m) holds the vehicle up */
} fw_plant_params;

typedef struct {
  fw_controller_params controller; /* section fw_controller */
  fw_imu_params sensors;           /* section fw_sensors */
  fw_plant_params plant;           /* section fw_motor */
  fw_position_params position;     /* section fw_position */
  fw_trajectory_params trajectory; /* section fw_trajectory */
} fw_params;

extern const cfs_param_table fw_controller_param_table;
extern const cfs_param_table fw_mahony_param_table; /* fw_mahony.*: into fw_controller.mahony */
extern const cfs_param_table fw_sensors_param_table;
extern const cfs_param_table fw_motor_param_table;
extern const cfs_param_table fw_position_param_table;
extern const cfs_param_table fw_trajectory_param_table;

void fw_controller_params_default(fw_controller_params *p);
void fw_sensors_params_default(fw_imu_params *p);
void fw_motor_params_default(fw_plant_params *p);
void fw_position_params_default(fw_position_params *p);
void fw_trajectory_params_default(fw_trajectory_params *p);

/* All five sections. */
void fw_params_default(fw_params *p);

/* The mass/inertia set selected by p->airframe. */
const fw_airframe_params *fw_plant_airframe(const fw_plant_params *p);

#endif
