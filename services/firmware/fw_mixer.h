/* fw_mixer: the firmware's legacy quad-X power distribution and cap
 * (docs/model/cf2-firmware.md 7.1-7.2).
 *
 *   r = trunc_int16(roll / 2), p = trunc_int16(pitch / 2), y = yaw      (toward zero)
 *   M1 = T - r + p + y    M2 = T - r - p - y    M3 = T + r - p + y    M4 = T + r + p - y
 * computed in floating point from the float thrust T, stored as int32 (truncated), uncapped.
 * After battery compensation (fw_motor) the cap lowers EVERY motor by (max - 65535) when the
 * largest exceeds 65535, keeping the moment differential, and then raises each motor to
 * idle_thrust; negative values become 0 (or idle). */
#ifndef FW_MIXER_H
#define FW_MIXER_H

#include <stdint.h>

#include "fw_types.h"

typedef struct {
  double idle_thrust; /* lowest motor ratio while armed, 0..65535 (0 on an auto-arming cf2) */
} fw_mixer_params;

/* powerDistribution: control -> uncapped per-motor commands, 0..65535 scale. */
void fw_mixer_distribute(const fw_control *control, int32_t motor_uncapped[FW_MOTORS]);

/* powerDistributionCap: uniform reduction above 65535, then the idle floor; uint16 ratios. */
void fw_mixer_cap(const fw_mixer_params *p, const int32_t motor_req[FW_MOTORS],
                  uint16_t motor_ratio[FW_MOTORS]);

#endif
