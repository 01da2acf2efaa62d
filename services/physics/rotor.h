/* rotor: PWM -> rotor thrust, speed, yaw reaction torque and rotor drag
 * (docs/model/paper-2022.md 5.5).
 *
 * Motor layout (body frame, +x forward, +y left, +z up), Crazyflie legacy quad-X:
 *   M1 (+a, -a) front-right, yaw sign +1     M2 (-a, -a) back-right, yaw sign -1
 *   M3 (-a, +a) back-left,   yaw sign +1     M4 (+a, +a) front-left, yaw sign -1
 * with a = arm_m. */
#ifndef ROTOR_H
#define ROTOR_H

#define ROTOR_COUNT 4

/* How the thrust fit's argument q is formed from the motor PWM. */
typedef enum {
  ROTOR_THRUST_FACTOR = 0, /* q = pwm_factor * PWM (the paper's tables, pwm_factor 1.03) */
  ROTOR_THRUST_OFFSET = 1  /* q = PWM + pwm_offset (the repo's HEAD code, offset 1000) */
} rotor_thrust_map;

typedef struct {
  int thrust_map;       /* rotor_thrust_map */
  double pwm_factor;    /* dimensionless, FACTOR map */
  double pwm_offset;    /* PWM counts, OFFSET map */
  double thrust_c2;     /* N per q^2 */
  double thrust_c1;     /* N per q */
  double thrust_c0;     /* N */
  double speed_c1;      /* rad/s per PWM count */
  double speed_c0;      /* rad/s */
  double yaw_torque_c1; /* N m per N of thrust */
  double yaw_torque_c0; /* N m */
  double arm_m;         /* motor offset along body x and y, m */
  double drag_xy;       /* rotor drag, N per (m/s) per (rad/s) of summed rotor speed */
  double drag_z;        /* same, along z */
} rotor_params;

/* Thrust of one rotor in N from its PWM command (0..65535). */
double rotor_thrust_n(const rotor_params *p, double pwm);

/* Rotor speed in rad/s from the raw PWM (no factor or offset, as in the code). */
double rotor_speed_rads(const rotor_params *p, double pwm);

/* Magnitude of the yaw reaction torque of one rotor in N m, from its thrust in N. */
double rotor_yaw_torque_nm(const rotor_params *p, double thrust_n);

/* Body-frame torque in N m from the four rotor thrusts: arm moments plus yaw reactions. */
void rotor_body_torque(const rotor_params *p, const double thrust_n[ROTOR_COUNT],
                       double torque_b[3]);

/* Rotor drag d = -K_d o (sum omega_i) v_W in N, component-wise, still in the world frame. */
void rotor_drag_world(const rotor_params *p, const double pwm[ROTOR_COUNT],
                      const double vel_world[3], double drag_w[3]);

/* The force and torque the paper's ForceController applies in the BODY frame:
 *   force_b  = (0, 0, sum F_i) + R d      (R body->world; the code's quirk: the world-frame drag is
 *                                          rotated once more when applied in the body frame, R^2 d)
 *   torque_b = rotor_body_torque(F). */
void rotor_body_wrench(const rotor_params *p, const double pwm[ROTOR_COUNT],
                       const double quat_xyzw[4], const double vel_world[3], double force_b[3],
                       double torque_b[3]);

#endif
