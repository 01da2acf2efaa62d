#include "fw_motor.h"

#include <math.h>

#define FW_PI 3.14159265358979323846
#define FW_UINT16_MAX 65535.0

double fw_battery_filter_step(const fw_motor_params *p, double filtered_v, double measured_v) {
  return filtered_v + p->battery_filter_gain * (measured_v - filtered_v);
}

/* Largest real root of v^3 + a v^2 + b v + c = 0 (Cardano; trigonometric form for three). */
static double monic_cubic_root(double a, double b, double c) {
  const double p = b - a * a / 3.0;
  const double q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
  const double disc = q * q / 4.0 + p * p * p / 27.0;
  double t;
  if (disc >= 0.0) {
    const double sq = sqrt(disc);
    t = cbrt(-q / 2.0 + sq) + cbrt(-q / 2.0 - sq);
  } else { /* p < 0 here */
    const double m = 2.0 * sqrt(-p / 3.0);
    t = m * cos(acos(3.0 * q / (p * m)) / 3.0);
  }
  return t - a / 3.0;
}

double fw_motor_voltage_for_thrust(const fw_motor_params *p, double thrust_n) {
  const double c0 = p->thrust_c0 - thrust_n;
  if (p->thrust_c3 != 0.0)
    return monic_cubic_root(p->thrust_c2 / p->thrust_c3, p->thrust_c1 / p->thrust_c3,
                            c0 / p->thrust_c3);
  if (p->thrust_c2 != 0.0) { /* quadratic fit: the larger root */
    const double disc = p->thrust_c1 * p->thrust_c1 - 4.0 * p->thrust_c2 * c0;
    return (-p->thrust_c1 + sqrt(disc)) / (2.0 * p->thrust_c2);
  }
  return -c0 / p->thrust_c1;
}

double fw_motor_thrust_at_voltage(const fw_motor_params *p, double v) {
  const double f = p->thrust_c0 + v * (p->thrust_c1 + v * (p->thrust_c2 + v * p->thrust_c3));
  return f > 0.0 ? f : 0.0;
}

int32_t fw_motor_compensate(const fw_motor_params *p, int32_t command, double filtered_v) {
  const double thrust_n = (double)command / FW_UINT16_MAX * p->thrust_max_n;
  if (thrust_n < p->thrust_min_n || filtered_v < p->battery_min_v) return 0;
  const double voltage = fw_motor_voltage_for_thrust(p, thrust_n);
  if (!isfinite(voltage)) return 0;
  return (int32_t)(FW_UINT16_MAX * voltage / filtered_v);
}

double fw_motor_duty(const fw_motor_params *p, uint16_t ratio) {
  if (p->pwm_bits <= 0 || p->pwm_bits > 16) return ratio / FW_UINT16_MAX;
  const unsigned shift = 16u - (unsigned)p->pwm_bits;
  return (double)(ratio >> shift) / (double)(1u << p->pwm_bits);
}

void fw_motor_reset(fw_motor_state *s, double thrust_n) {
  for (int i = 0; i < FW_MOTORS; i++)
    s->thrust_n[i] = thrust_n;
}

void fw_motor_step(const fw_motor_params *p, fw_motor_state *s, const double duty[FW_MOTORS],
                   double dt_s) {
  /* exact discretisation of the first-order lag for a held target */
  const double alpha =
      p->lag_time_constant_s > 0.0 ? 1.0 - exp(-dt_s / p->lag_time_constant_s) : 1.0;
  for (int i = 0; i < FW_MOTORS; i++) {
    const double target = fw_motor_thrust_at_voltage(p, duty[i] * p->battery_v);
    s->thrust_n[i] += alpha * (target - s->thrust_n[i]);
  }
}

void fw_motor_body_wrench(const fw_motor_params *p, const double f[FW_MOTORS], double lift_gain,
                          double force_b[3], double torque_b[3]) {
  const double d = p->arm_length_m * cos(FW_PI / 4.0);
  const double l1 = lift_gain * f[0], l2 = lift_gain * f[1], l3 = lift_gain * f[2],
               l4 = lift_gain * f[3];
  force_b[0] = force_b[1] = 0.0;
  force_b[2] = l1 + l2 + l3 + l4;
  /* r x (0, 0, F) = (r_y F, -r_x F, 0) for each motor */
  torque_b[0] = d * (-l1 - l2 + l3 + l4);
  torque_b[1] = d * (-l1 + l2 + l3 - l4);
  torque_b[2] = p->thrust_to_torque_m * (-f[0] + f[1] - f[2] + f[3]);
}
