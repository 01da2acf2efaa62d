#include "sensors_params.h"

#include <string.h>

static const cfs_param_def sensors_defs[] = {
    CFS_PARAM_D(sensors_params, gravity, "sensors.gravity", 9.81, (0, 100),
                "gravity the accelerometer adds in the body frame, m/s^2"),
    CFS_PARAM_D(sensors_params, rate_hz, "sensors.rate_hz", 240.0, (1, 10000),
                "IMU rate; velocity is differentiated over 1/rate_hz, Hz"),
};

const cfs_param_table sensors_param_table = {
    "sensors", sensors_defs, sizeof sensors_defs / sizeof sensors_defs[0], sizeof(sensors_params)};

void sensors_params_default(sensors_params *p) {
  memset(p, 0, sizeof *p);
  cfs_params_default(&sensors_param_table, p);
}
