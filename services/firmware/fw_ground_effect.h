/* fw_ground_effect: lift gain near the ground, Cheeseman & Bennett (1955):
 *   T_in / T_out = 1 / (1 - (R / (4 h))^2)
 * for rotor radius R at height h above the ground. The formula is singular at h = R/4; it is
 * made continuous and bounded by capping (R / 4h)^2 at 1 - 1/max_gain, so the gain rises
 * smoothly to max_gain and stays there down to (and below) the ground. */
#ifndef FW_GROUND_EFFECT_H
#define FW_GROUND_EFFECT_H

typedef struct {
  double rotor_radius_m;  /* propeller radius, m */
  double max_gain;        /* cap of the thrust ratio, 1; 1 disables the effect */
  double ground_height_m; /* world z of the ground, m */
} fw_ground_effect_params;

/* Thrust ratio (>= 1) for a rotor plane at world height z_m. */
double fw_ground_effect_gain(const fw_ground_effect_params *p, double z_m);

#endif
