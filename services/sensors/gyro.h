/* gyro: the paper's gyroscope is the simulator's angular velocity passed on unchanged: world
 * frame, rad/s, no noise or bias (docs/model/paper-2022.md 5.7). Kept as a function so a noisy or
 * body-frame model can replace it. */
#ifndef GYRO_H
#define GYRO_H

void gyro_update(const double omega_world_rads[3], double gyro_rads[3]);

#endif
