#include "gyro.h"

void gyro_update(const double omega_world_rads[3], double gyro_rads[3]) {
  for (int i = 0; i < 3; i++)
    gyro_rads[i] = omega_world_rads[i];
}
