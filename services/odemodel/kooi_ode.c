#include "kooi_ode.h"
#include "cfs_units.h"

#include <math.h>
#include <stddef.h>

/* M_PI is not in strict C11 */
#define KOOI_ODE_PI 3.14159265358979323846

static const cfs_param_def kooi_ode_param_defs[] = {
    CFS_PARAM_D(kooi_ode_params, mass_kg, "ode.mass", 0.03303, (0.001, 10),
                "mass of the identified (OptiTrack) Crazyflie [kg]"),
    CFS_PARAM_D(kooi_ode_params, gain, "ode.gain", 1.1094, (0, 10),
                "steady-state attitude gain K, angle -> K * commanded angle [-]"),
    CFS_PARAM_D(kooi_ode_params, tau_s, "ode.tau", 0.183806, (1e-3, 10),
                "attitude time constant [s]"),
    CFS_PARAM_D(kooi_ode_params, thrust_a, "ode.thrust_a", -15.4666,
                (-10000, 0, CFS_PARAM_MAX_OPEN),
                "thrust state space A in dT/dt = A T + B pwm [1/s]"),
    CFS_PARAM_D(kooi_ode_params, thrust_b, "ode.thrust_b", 1.0, (-1000, 1000),
                "thrust state space B in dT/dt = A T + B pwm [1/s]"),
    CFS_PARAM_D(kooi_ode_params, thrust_c, "ode.thrust_c", 3.5616e-5, (-1, 1),
                "thrust state space C in F/rotor = C T + D pwm [N per unit T]"),
    CFS_PARAM_D(kooi_ode_params, thrust_d, "ode.thrust_d", 7.2345e-8, (-1, 1),
                "thrust state space D in F/rotor = C T + D pwm [N/PWM]"),
    CFS_PARAM_D(kooi_ode_params, pwm_fit_a, "ode.pwm_fit_a", 2.130295e-11,
                (0, 1e-6, CFS_PARAM_MIN_OPEN),
                "force_to_pwm fit F = 4 (a p^2 + b p) + c: a [N/PWM^2]"),
    CFS_PARAM_D(kooi_ode_params, pwm_fit_b, "ode.pwm_fit_b", 1.032633e-6, (-1e-3, 1e-3),
                "force_to_pwm fit F = 4 (a p^2 + b p) + c: b [N/PWM]"),
    CFS_PARAM_D(kooi_ode_params, pwm_fit_c, "ode.pwm_fit_c", 5.485e-4, (-0.1, 0.1),
                "force_to_pwm fit F = 4 (a p^2 + b p) + c: c, not times 4 [N]"),
    CFS_PARAM_D(kooi_ode_params, rotor_speed_slope, "ode.rotor_speed_slope", 0.04076521, (0, 1),
                "rotor speed per PWM [rad/s per PWM]"),
    CFS_PARAM_D(kooi_ode_params, rotor_speed_offset, "ode.rotor_speed_offset", 380.8359, (0, 10000),
                "rotor speed at PWM 0 [rad/s]"),
    CFS_PARAM_D(kooi_ode_params, drag_xy, "ode.drag_xy", 9.1785e-7, (0, 1e-3),
                "horizontal rotor drag per summed rotor speed [N/(m/s) per rad/s]"),
    CFS_PARAM_D(kooi_ode_params, drag_z, "ode.drag_z", 10.311e-7, (0, 1e-3),
                "vertical rotor drag per summed rotor speed [N/(m/s) per rad/s]"),
    CFS_PARAM_D(kooi_ode_params, gravity_mps2, "ode.gravity", 9.81, (0, 100), "gravity [m/s^2]"),
    CFS_PARAM_I(kooi_ode_params, rate_hz, "ode.rate_hz", 50, (1, 10000),
                "RK4 integration rate [Hz]"),
};

const cfs_param_table kooi_ode_param_table = {
    "ode", kooi_ode_param_defs, sizeof kooi_ode_param_defs / sizeof kooi_ode_param_defs[0],
    sizeof(kooi_ode_params)};

/* Fill a params struct from a table's defaults (the lead folds this into the runtime later). */
void kooi_ode_params_default(kooi_ode_params *p) {
  cfs_params_default(&kooi_ode_param_table, p);
}

double kooi_ode_force_to_pwm(const kooi_ode_params *p, double force_n) {
  const double a = KOOI_ODE_ROTORS * p->pwm_fit_a;
  const double b = KOOI_ODE_ROTORS * p->pwm_fit_b;
  const double c = p->pwm_fit_c - force_n;
  return (-b + sqrt(b * b - 4.0 * a * c)) / (2.0 * a);
}

double kooi_ode_hover_pwm(const kooi_ode_params *p) {
  /* dT/dt = 0 gives T = -B pwm / A, so the total force is 4 (-C B / A + D) pwm. */
  const double force_per_pwm =
      KOOI_ODE_ROTORS * (-p->thrust_c * p->thrust_b / p->thrust_a + p->thrust_d);
  return p->mass_kg * p->gravity_mps2 / force_per_pwm;
}

void kooi_ode_init_state(const double pos_m[3], kooi_ode_state *state) {
  for (int i = 0; i < KOOI_ODE_NSTATE; i++)
    state->vec[i] = 0.0;
  state->vec[KOOI_ODE_X] = pos_m[0];
  state->vec[KOOI_ODE_Y] = pos_m[1];
  state->vec[KOOI_ODE_Z] = pos_m[2];
}

void kooi_ode_derivative(const kooi_ode_params *p, const kooi_ode_state *state,
                         const kooi_ode_input *input, kooi_ode_state *dstate) {
  const double *s = state->vec;
  double *ds = dstate->vec;
  const double phi = s[KOOI_ODE_ROLL];
  const double theta = s[KOOI_ODE_PITCH];

  const double force_n =
      KOOI_ODE_ROTORS * (p->thrust_c * s[KOOI_ODE_THRUST] + p->thrust_d * input->thrust_pwm);
  /* Drag scales with the summed rotor speed at the PWM that would give this force. */
  const double drag_pwm = kooi_ode_force_to_pwm(p, force_n);
  const double rotor_speed_sum_rads =
      KOOI_ODE_ROTORS * (p->rotor_speed_slope * drag_pwm + p->rotor_speed_offset);
  const double drag_xy = p->drag_xy * rotor_speed_sum_rads;
  const double drag_z = p->drag_z * rotor_speed_sum_rads;

  ds[KOOI_ODE_X] = s[KOOI_ODE_VX];
  ds[KOOI_ODE_Y] = s[KOOI_ODE_VY];
  ds[KOOI_ODE_Z] = s[KOOI_ODE_VZ];
  /* Kooi's model applies the drag inside the tilt projection; kept as identified. */
  ds[KOOI_ODE_VX] = sin(theta) * (force_n - drag_xy * s[KOOI_ODE_VX]) / p->mass_kg;
  ds[KOOI_ODE_VY] = sin(phi) * cos(theta) * (force_n - drag_xy * s[KOOI_ODE_VY]) / p->mass_kg;
  ds[KOOI_ODE_VZ] =
      cos(phi) * cos(theta) * (force_n - drag_z * s[KOOI_ODE_VZ]) / p->mass_kg - p->gravity_mps2;
  ds[KOOI_ODE_ROLL] = (p->gain * input->roll_deg * CFS_DEG_TO_RAD - phi) / p->tau_s;
  ds[KOOI_ODE_PITCH] = (p->gain * input->pitch_deg * CFS_DEG_TO_RAD - theta) / p->tau_s;
  ds[KOOI_ODE_THRUST] = p->thrust_a * s[KOOI_ODE_THRUST] + p->thrust_b * input->thrust_pwm;
}

/* out = base + scale * slope */
static void state_axpy(const kooi_ode_state *base, double scale, const kooi_ode_state *slope,
                       kooi_ode_state *out) {
  for (int i = 0; i < KOOI_ODE_NSTATE; i++)
    out->vec[i] = base->vec[i] + scale * slope->vec[i];
}

void kooi_ode_rk4_step(const kooi_ode_params *p, kooi_ode_state *state, const kooi_ode_input *input,
                       double h_s) {
  kooi_ode_state k1, k2, k3, k4, probe;
  kooi_ode_derivative(p, state, input, &k1);
  state_axpy(state, 0.5 * h_s, &k1, &probe);
  kooi_ode_derivative(p, &probe, input, &k2);
  state_axpy(state, 0.5 * h_s, &k2, &probe);
  kooi_ode_derivative(p, &probe, input, &k3);
  state_axpy(state, h_s, &k3, &probe);
  kooi_ode_derivative(p, &probe, input, &k4);
  for (int i = 0; i < KOOI_ODE_NSTATE; i++) {
    state->vec[i] += h_s / 6.0 * (k1.vec[i] + 2.0 * k2.vec[i] + 2.0 * k3.vec[i] + k4.vec[i]);
  }
}

void kooi_ode_step(const kooi_ode_params *p, kooi_ode_state *state, const kooi_ode_input *input) {
  kooi_ode_rk4_step(p, state, input, 1.0 / (double)p->rate_hz);
}

void kooi_ode_export(const kooi_ode_state *state, kooi_ode_output *out) {
  const double *s = state->vec;
  const double roll = s[KOOI_ODE_ROLL];
  const double pitch = s[KOOI_ODE_PITCH];
  const double yaw = 0.0; /* the model has no yaw */

  for (int i = 0; i < 3; i++) {
    out->pos_m[i] = s[KOOI_ODE_X + i];
    out->vel_mps[i] = s[KOOI_ODE_VX + i];
  }
  /* The seed logs the ODE with the same single pitch inversion as the white-box model. */
  out->euler_deg[0] = roll * CFS_RAD_TO_DEG;
  out->euler_deg[1] = -pitch * CFS_RAD_TO_DEG;
  out->euler_deg[2] = yaw * CFS_RAD_TO_DEG;

  /* q = qz(yaw) * qy(pitch) * qx(roll), i.e. R = Rz Ry Rx, as PyBullet's getQuaternionFromEuler */
  const double cr = cos(0.5 * roll), sr = sin(0.5 * roll);
  const double cp = cos(0.5 * pitch), sp = sin(0.5 * pitch);
  const double cy = cos(0.5 * yaw), sy = sin(0.5 * yaw);
  out->quat_xyzw[0] = sr * cp * cy - cr * sp * sy;
  out->quat_xyzw[1] = cr * sp * cy + sr * cp * sy;
  out->quat_xyzw[2] = cr * cp * sy - sr * sp * cy;
  out->quat_xyzw[3] = cr * cp * cy + sr * sp * sy;
}
