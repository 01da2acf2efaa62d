/* fw_motor: brushed motors with the firmware's battery compensation
 * (docs/model/cf2-firmware.md 7.2-7.4), and the plant side they drive: motor voltage -> static
 * thrust -> first-order lag.
 *
 * Firmware side (1 kHz):
 *   V_f  += gain (V_bat - V_f)                                  (starts at 4.2 V)
 *   f     = cmd / 65535 thrust_max;  0 if f < thrust_min (dead zone below cmd ~7000) or V_f < min
 *   V     = the real root of f = c0 + c1 V + c2 V^2 + c3 V^3   (Cardano)
 *   req   = int32(65535 V / V_f)                                (may exceed 65535; the cap follows)
 *   duty  = PWM with pwm_bits resolution of the capped uint16 ratio
 * Plant side: V_motor = duty V_bat, f_static = max(0, cubic(V_motor)), then
 *   f += (f_static - f)(1 - exp(-dt / tau)).
 * With V_f = V_bat and no PWM quantisation the chain is exactly f = cmd thrust_max / 65535
 * above the dead zone, as long as the ratio stays within 65535.
 *
 * Geometry (body FLU, d = arm_length / sqrt 2): M1 (+d, -d) CCW prop, M2 (-d, -d) CW,
 * M3 (-d, +d) CCW, M4 (+d, +d) CW; a CCW prop pushes the body clockwise (-z). */
#ifndef FW_MOTOR_H
#define FW_MOTOR_H

#include <stdint.h>

#include "fw_types.h"

typedef struct {
  double thrust_c0, thrust_c1, thrust_c2, thrust_c3; /* f = c0 + c1 V + c2 V^2 + c3 V^3: N, N/V,
                                                        N/V^2, N/V^3 */
  double thrust_min_n;                               /* compensation dead zone, N per motor */
  double thrust_max_n;                               /* thrust of a 65535 command, N per motor */
  double battery_v;                                  /* plant battery voltage, V */
  double battery_filter_gain;   /* firmware's battery filter gain per 1 kHz tick, 1 */
  double battery_filter_init_v; /* its initial value, V */
  double battery_min_v;         /* below this filtered voltage the compensation outputs 0, V */
  long pwm_bits;                /* PWM resolution, bits (8 on cf2); 0 = continuous */
  double lag_time_constant_s;   /* first-order motor/propeller lag of the thrust, s; 0 = none */
  double thrust_to_torque_m;    /* yaw reaction torque per N of thrust, N m/N */
  double arm_length_m;          /* centre to motor axis, m */
} fw_motor_params;

/* Battery voltage filter step (batteryCompensation's first line). */
double fw_battery_filter_step(const fw_motor_params *p, double filtered_v, double measured_v);

/* Motor voltage in V that the thrust fit maps to thrust_n (the fit's real root). */
double fw_motor_voltage_for_thrust(const fw_motor_params *p, double thrust_n);

/* Static thrust of one motor at voltage_v, N (the fit, never negative). */
double fw_motor_thrust_at_voltage(const fw_motor_params *p, double voltage_v);

/* motorsCompensateBatteryVoltage: per-motor thrust command -> uncapped PWM ratio. */
int32_t fw_motor_compensate(const fw_motor_params *p, int32_t command, double filtered_v);

/* The duty cycle (0..1) the timer produces for a ratio: floor to pwm_bits, period 2^bits. */
double fw_motor_duty(const fw_motor_params *p, uint16_t ratio);

/* The plant's motors: the thrust each one produces now. */
typedef struct {
  double thrust_n[FW_MOTORS];
} fw_motor_state;

/* Sets every motor's current thrust to thrust_n (0 = stopped; m g / 4 = spinning at hover). */
void fw_motor_reset(fw_motor_state *s, double thrust_n);

/* Advances the lag by dt_s towards the static thrust of each duty (0..1). */
void fw_motor_step(const fw_motor_params *p, fw_motor_state *s, const double duty[FW_MOTORS],
                   double dt_s);

/* Body-frame force and torque of the four thrusts; lift_gain (ground effect) scales the lift
 * and its arm moments, not the reaction torque. */
void fw_motor_body_wrench(const fw_motor_params *p, const double thrust_n[FW_MOTORS],
                          double lift_gain, double force_b[3], double torque_b[3]);

#endif
