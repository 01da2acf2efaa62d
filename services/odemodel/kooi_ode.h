/* kooi_ode: the Kooi & Babuska black-box Crazyflie model (IROS 2021) as the paper-2022 validation
 * used it (docs/model/paper-2022.md section 6), integrated with fixed-step RK4.
 *
 * Pure model code: a const params struct, a state vector, pure functions. No DDS, no I/O.
 *
 * State vector (KOOI_ODE_* indices): x, y, z [m, world, z up], vx, vy, vz [m/s, world],
 * roll phi, pitch theta [rad], and the unobservable thrust state T (unit PWM*s).
 * Input: commanded thrust PWM (0..65535) and commanded roll/pitch in DEGREES.
 * Positive theta accelerates toward +x (the PyBullet pitch sense, not the Crazyflie one). */
#ifndef KOOI_ODE_H
#define KOOI_ODE_H

#include "cfs_param.h"

enum {
  KOOI_ODE_X,
  KOOI_ODE_Y,
  KOOI_ODE_Z,
  KOOI_ODE_VX,
  KOOI_ODE_VY,
  KOOI_ODE_VZ,
  KOOI_ODE_ROLL,   /* phi [rad] */
  KOOI_ODE_PITCH,  /* theta [rad] */
  KOOI_ODE_THRUST, /* thrust state T of the first-order thrust model */
  KOOI_ODE_NSTATE
};

/* The ODE lumps the four rotors into one force; 4 is geometry, not a tunable constant. */
#define KOOI_ODE_ROTORS 4

typedef struct {
  double mass_kg;
  double gain;     /* K: steady-state attitude gain, theta -> K * theta_c */
  double tau_s;    /* attitude time constant */
  double thrust_a; /* thrust state space: dT/dt = A T + B pwm, F/rotor = C T + D pwm */
  double thrust_b;
  double thrust_c;
  double thrust_d;
  double pwm_fit_a; /* force_to_pwm inverts F = 4 (a p^2 + b p) + c  [N] */
  double pwm_fit_b;
  double pwm_fit_c;          /* NOT multiplied by the rotor count (as in the seed code) */
  double rotor_speed_slope;  /* rotor speed = slope * pwm + offset  [rad/s per PWM] */
  double rotor_speed_offset; /* [rad/s] */
  double drag_xy;            /* rotor drag per (rad/s of rotor speed) per (m/s)  [N s^2/(m rad)] */
  double drag_z;
  double gravity_mps2;
  long rate_hz; /* integration rate; step h = 1 / rate_hz */
} kooi_ode_params;

typedef struct {
  double vec[KOOI_ODE_NSTATE];
} kooi_ode_state;

typedef struct {
  double thrust_pwm;
  double roll_deg;  /* commanded phi_c */
  double pitch_deg; /* commanded theta_c (PyBullet sense: positive toward +x) */
} kooi_ode_input;

/* The outputs in the white-box export layout. */
typedef struct {
  double pos_m[3];
  double euler_deg[3]; /* "Crazyflie" attitude: roll = phi, pitch = -theta, yaw = 0 */
  double quat_xyzw[4]; /* body->world from (roll phi, pitch theta, yaw 0), PyBullet order */
  double vel_mps[3];
} kooi_ode_output;

extern const cfs_param_table kooi_ode_param_table;

void kooi_ode_params_default(kooi_ode_params *p);

/* Positive root of 4 (a p^2 + b p) + c = force. Below c (or for an unreachable negative force)
 * the root is negative or NaN, exactly as the seed's formula. */
double kooi_ode_force_to_pwm(const kooi_ode_params *p, double force_n);

/* Thrust PWM whose steady state (dT/dt = 0) balances the weight: 34106.2 for 33.03 g. */
double kooi_ode_hover_pwm(const kooi_ode_params *p);

/* Rest at pos_m with zero velocity, level attitude and thrust state 0 (as the seed's reset). */
void kooi_ode_init_state(const double pos_m[3], kooi_ode_state *state);

void kooi_ode_derivative(const kooi_ode_params *p, const kooi_ode_state *state,
                         const kooi_ode_input *input, kooi_ode_state *dstate);

/* One classical RK4 step of h_s seconds with the input held constant; updates state in place. */
void kooi_ode_rk4_step(const kooi_ode_params *p, kooi_ode_state *state, const kooi_ode_input *input,
                       double h_s);

/* One engine tick: RK4 over 1 / rate_hz. */
void kooi_ode_step(const kooi_ode_params *p, kooi_ode_state *state, const kooi_ode_input *input);

void kooi_ode_export(const kooi_ode_state *state, kooi_ode_output *out);

#endif
