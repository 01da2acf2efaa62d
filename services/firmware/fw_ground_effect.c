#include "fw_ground_effect.h"

double fw_ground_effect_gain(const fw_ground_effect_params *p, double z_m) {
  if (!(p->max_gain > 1.0)) return 1.0;
  const double ratio_sq_cap = 1.0 - 1.0 / p->max_gain; /* where the formula reaches max_gain */
  const double h = z_m - p->ground_height_m;
  double ratio_sq = ratio_sq_cap;
  if (h > 0.0) {
    const double ratio = p->rotor_radius_m / (4.0 * h);
    if (ratio * ratio < ratio_sq_cap) ratio_sq = ratio * ratio;
  }
  return 1.0 / (1.0 - ratio_sq);
}
