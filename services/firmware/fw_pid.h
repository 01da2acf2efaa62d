/* fw_pid: the firmware's PID primitive, current version (docs/model/cf2-firmware.md 5.1-5.2).
 *
 * One update, in this order:
 *   error  = desired - measured                       (wrapped once into [-180, 180] for yaw)
 *   P      = kp error
 *   deriv  = -(measured - prev_measured) / dt         (on the measurement: no setpoint kick;
 *                                                      wrapped for yaw; optional lpf2p; NaN -> 0)
 *   D      = kd deriv
 *   integ  = clamp(integ + error dt, +-i_limit)       (before use; i_limit 0 = unlimited)
 *   I      = ki integ
 *   FF     = kff desired
 *   out    = clamp(P + D + I + FF, +-output_limit)    (output_limit 0 = unlimited)
 *   prev_measured = measured
 * There is no anti-windup beyond the integral clamp. */
#ifndef FW_PID_H
#define FW_PID_H

#include <stdbool.h>

#include "fw_lpf2p.h"

typedef struct {
  double kp, ki, kd, kff;    /* output per error unit; ki per (unit s); kd per (unit/s) */
  double i_limit;            /* clamp of the integral state, error unit x s; 0 = none */
  double output_limit;       /* clamp of the output, output unit; 0 = none */
  long d_filter_enable;      /* 1: the derivative goes through an lpf2p filter */
  double d_filter_cutoff_hz; /* its cutoff, sampled at 1 / dt */
} fw_pid_gains;

typedef struct {
  double dt_s; /* fixed update period */
  double desired, error, prev_measured, integ, deriv;
  double out_p, out_i, out_d, out_ff; /* the last update's terms, for logging */
  int d_filter_active;                /* the D filter is enabled and designed */
  fw_lpf2p_coeffs d_coeffs;
  fw_lpf2p_state d_filter;
} fw_pid_state;

/* Zeroes everything, sets dt and designs the D filter (pidInit). */
void fw_pid_init(fw_pid_state *s, const fw_pid_gains *g, double dt_s);

/* pidReset(actual): error, integral and derivative to 0, prev_measured = actual. The D filter's
 * state is not touched. */
void fw_pid_reset(fw_pid_state *s, double actual);

/* filterReset: redesigns the D filter from g and zeroes its delay line. */
void fw_pid_reset_filter(fw_pid_state *s, const fw_pid_gains *g);

/* One update (pidSetDesired + pidUpdate); is_yaw_angle wraps error and derivative by 360. */
double fw_pid_update(const fw_pid_gains *g, fw_pid_state *s, double desired, double measured,
                     bool is_yaw_angle);

/* Wraps an angle difference once into [-180, 180] deg by +-360 (the PID's yaw handling). */
double fw_pid_wrap_once_deg(double angle_deg);

#endif
