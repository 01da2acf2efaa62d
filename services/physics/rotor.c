#include "rotor.h"

#include "attitude_math.h"

/* Motor arm directions (multiplied by arm_m) and yaw reaction signs, in motor order M1..M4. */
static const double motor_dir[ROTOR_COUNT][2] = {{1, -1}, {-1, -1}, {-1, 1}, {1, 1}};
static const double motor_yaw_sign[ROTOR_COUNT] = {1, -1, 1, -1};

double rotor_thrust_n(const rotor_params *p, double pwm) {
  const double q = p->thrust_map == ROTOR_THRUST_OFFSET ? pwm + p->pwm_offset : p->pwm_factor * pwm;
  return p->thrust_c2 * q * q + p->thrust_c1 * q + p->thrust_c0;
}

double rotor_speed_rads(const rotor_params *p, double pwm) {
  return p->speed_c1 * pwm + p->speed_c0;
}

double rotor_yaw_torque_nm(const rotor_params *p, double thrust_n) {
  return p->yaw_torque_c1 * thrust_n + p->yaw_torque_c0;
}

void rotor_body_torque(const rotor_params *p, const double thrust_n[ROTOR_COUNT],
                       double torque_b[3]) {
  torque_b[0] = torque_b[1] = torque_b[2] = 0.0;
  for (int i = 0; i < ROTOR_COUNT; i++) {
    const double rx = motor_dir[i][0] * p->arm_m, ry = motor_dir[i][1] * p->arm_m;
    /* r x (0, 0, F) = (ry F, -rx F, 0) */
    torque_b[0] += ry * thrust_n[i];
    torque_b[1] += -rx * thrust_n[i];
    torque_b[2] += motor_yaw_sign[i] * rotor_yaw_torque_nm(p, thrust_n[i]);
  }
}

void rotor_drag_world(const rotor_params *p, const double pwm[ROTOR_COUNT],
                      const double vel_world[3], double drag_w[3]) {
  double speed_sum = 0.0; /* rad/s; the paper's eq. 5 has 2 omega, the code does not */
  for (int i = 0; i < ROTOR_COUNT; i++)
    speed_sum += rotor_speed_rads(p, pwm[i]);
  drag_w[0] = -p->drag_xy * speed_sum * vel_world[0];
  drag_w[1] = -p->drag_xy * speed_sum * vel_world[1];
  drag_w[2] = -p->drag_z * speed_sum * vel_world[2];
}

void rotor_body_wrench(const rotor_params *p, const double pwm[ROTOR_COUNT],
                       const double quat_xyzw[4], const double vel_world[3], double force_b[3],
                       double torque_b[3]) {
  double thrust[ROTOR_COUNT], total = 0.0;
  for (int i = 0; i < ROTOR_COUNT; i++) {
    thrust[i] = rotor_thrust_n(p, pwm[i]);
    total += thrust[i];
  }
  double drag_w[3], drag_rotated[3];
  rotor_drag_world(p, pwm, vel_world, drag_w);
  /* The code rotates the world-frame drag body->world and then applies it as a body force. */
  quat_rotate(quat_xyzw, drag_w, drag_rotated);
  force_b[0] = drag_rotated[0];
  force_b[1] = drag_rotated[1];
  force_b[2] = total + drag_rotated[2];
  rotor_body_torque(p, thrust, torque_b);
}
