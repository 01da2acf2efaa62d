#include "fw_mixer.h"

#define FW_UINT16_MAX 65535

void fw_mixer_distribute(const fw_control *c, int32_t m[FW_MOTORS]) {
  /* C's float-to-integer conversion truncates toward zero, as the firmware's casts do */
  const int16_t r = (int16_t)(c->roll / 2.0);
  const int16_t p = (int16_t)(c->pitch / 2.0);
  const int16_t y = c->yaw;
  m[0] = (int32_t)(c->thrust - r + p + y);
  m[1] = (int32_t)(c->thrust - r - p - y);
  m[2] = (int32_t)(c->thrust + r - p + y);
  m[3] = (int32_t)(c->thrust + r + p - y);
}

void fw_mixer_cap(const fw_mixer_params *p, const int32_t req[FW_MOTORS],
                  uint16_t ratio[FW_MOTORS]) {
  int32_t highest = req[0];
  for (int i = 1; i < FW_MOTORS; i++)
    if (req[i] > highest) highest = req[i];
  const int32_t reduction = highest > FW_UINT16_MAX ? highest - FW_UINT16_MAX : 0;
  for (int i = 0; i < FW_MOTORS; i++) {
    int32_t v = req[i] - reduction;
    if (v < 0) v = 0;
    double out = (double)v;
    if (out < p->idle_thrust) out = p->idle_thrust;
    if (out > FW_UINT16_MAX) out = FW_UINT16_MAX;
    ratio[i] = (uint16_t)out;
  }
}
