/* state_feedback: an attitude controller written against the cfsim SDK, in place of the paper's
 * cascaded PID pair. Per axis, one state-feedback law on the angle error, its integral and the
 * measured body rate (gyro converted to deg/s and to the attitude's sign convention, so the
 * rate term damps without a derivative kick on set-point steps):
 *   delta_pwm = k_angle * e + k_integral * integral(e) - k_rate * omega_dps
 * and the X-configuration mixer of the Crazyflie. Pure functions: a const params struct and a
 * mutable state struct per vehicle. */
#ifndef STATE_FEEDBACK_H
#define STATE_FEEDBACK_H

typedef struct {
  double k_angle[3];         /* PWM per deg of attitude error (roll, pitch, yaw) */
  double k_integral[3];      /* PWM per deg s of integrated error */
  double k_rate[3];          /* PWM per deg/s of body rate */
  double integral_limit_pwm; /* bound on each integral term, PWM */
  double motor_pwm_max;      /* motor command range 0..max, PWM counts */
} state_feedback_params;

typedef struct {
  double integral_deg_s[3]; /* integrated attitude error */
} state_feedback_state;

/* The gains this example flies with. */
void state_feedback_default(state_feedback_params *p);

/* One attitude step of dt_s: set point and attitude in deg, gyro in rad/s -> PWM deltas. */
void state_feedback_update(const state_feedback_params *p, state_feedback_state *s, double dt_s,
                           const double attitude_des_deg[3], const double attitude_deg[3],
                           const double gyro_rads[3], double delta_pwm[3]);

/* Thrust plus roll/pitch/yaw deltas -> four motor PWMs (M1..M4), clipped to the range. */
void state_feedback_mix(const state_feedback_params *p, double thrust_pwm,
                        const double delta_pwm[3], double motor_pwm[4]);

#endif
