/* sensors_params: constants of the paper's simulated IMU (docs/model/paper-2022.md 5.7). */
#ifndef SENSORS_PARAMS_H
#define SENSORS_PARAMS_H

#include "cfs_param.h"

typedef struct {
  double gravity; /* m/s^2, magnitude of the gravity the accelerometer adds */
  double rate_hz; /* sensor rate; the accelerometer differentiates velocity at this rate */
} sensors_params;

extern const cfs_param_table sensors_param_table;

void sensors_params_default(sensors_params *p);

#endif
