#include "trajectory.h"

#include <math.h>
#include <string.h>

/* M_PI is not part of strict C11 */
#define PI 3.14159265358979323846

static const char *const shape_choices[] = {"lemniscate", "line", "triangle", "rectangle", NULL};
static const char *const client_choices[] = {"profile", "paper", NULL};

#define P(field, key, def, range, help) CFS_PARAM_D(trajectory_params, field, key, def, range, help)
static const cfs_param_def trajectory_defs[] = {
    CFS_PARAM_E(trajectory_params, shape, "trajectory.shape", TRAJECTORY_LEMNISCATE, shape_choices,
                "set-point shape: lemniscate, line, triangle or rectangle"),
    CFS_PARAM_I(trajectory_params, rows, "trajectory.rows", 3001, (1, 10000000),
                "run length in 240 Hz rows (paper: lemniscate 3001, line 1701, triangle 1501, "
                "rectangle 3751)"),
    P(rate_hz, "trajectory.rate_hz", 48.0, (1, 10000), "trajectory node rate, Hz"),
    P(x_kp, "trajectory.x_kp", 0.05, (0, 1000), "x PID kp, N/m"),
    P(x_ki, "trajectory.x_ki", 0.0001, (0, 1000), "x PID ki, N/(m s)"),
    P(x_kd, "trajectory.x_kd", 0.06, (0, 1000), "x PID kd, N s/m"),
    P(z_kp, "trajectory.z_kp", 0.2, (0, 1000), "z PID kp, N/m"),
    P(z_ki, "trajectory.z_ki", 0.0001, (0, 1000), "z PID ki, N/(m s)"),
    P(z_kd, "trajectory.z_kd", 0.4, (0, 1000), "z PID kd, N s/m"),
    P(i_clip, "trajectory.i_clip", 5000.0, (0, 1e6), "limit on each PID's integral term, N"),
    P(mass_ff_kg, "trajectory.mass_ff", 0.027, (0, 10),
      "mass of the gravity feed-forward, kg (27 g for every object, as in the paper)"),
    P(gravity, "trajectory.gravity", 9.81, (0, 100), "gravity of the feed-forward, m/s^2"),
    P(pitch_max_deg, "trajectory.pitch_max", 30.0, (0, 90), "commanded pitch limit, deg"),
    P(pwm_min, "trajectory.pwm_min", 10000.0, (0, 65535), "lowest thrust command, PWM counts"),
    P(pwm_max, "trajectory.pwm_max", 60000.0, (0, 65535), "highest thrust command, PWM counts"),
    P(pwm_fz_nonpositive, "trajectory.pwm_fz_nonpositive", 14000.0, (0, 65535),
      "thrust command when the z force is <= 0, PWM counts"),
    P(ftp_c2, "trajectory.ftp_c2", 2.130295e-11, (0, 1e-6, CFS_PARAM_MIN_OPEN),
      "force_to_pwm fit, N per motor per PWM^2"),
    P(ftp_c1, "trajectory.ftp_c1", 1.032633e-6, (-1e-3, 1e-3),
      "force_to_pwm fit, N per motor per PWM"),
    P(ftp_c0, "trajectory.ftp_c0", 5.485e-4, (-0.1, 0.1), "force_to_pwm fit constant (not x4), N"),
    CFS_PARAM_I(trajectory_params, pitch_sign, "trajectory.pitch_sign", 1, (-1, 1),
                "sign of the output pitch: +1 white-box object, -1 ODE object"),
    CFS_PARAM_E(trajectory_params, client, "trajectory.client", TRAJECTORY_CLIENT_PROFILE,
                client_choices,
                "under profile cf2firmware: profile = the firmware's position PIDs on "
                "fw_trajectory, paper = this x-z force PID on trajectory.shape (same path as "
                "paper2022)"),
};
#undef P

const cfs_param_table trajectory_param_table = {"trajectory", trajectory_defs,
                                                sizeof trajectory_defs / sizeof trajectory_defs[0],
                                                sizeof(trajectory_params)};

void trajectory_params_default(trajectory_params *p) {
  memset(p, 0, sizeof *p);
  cfs_params_default(&trajectory_param_table, p);
}

void trajectory_reset(trajectory_state *s) {
  s->index = 0;
  paper_pid_reset(&s->pid_x);
  paper_pid_reset(&s->pid_z);
}

static void set3(double v[3], double x, double y, double z) {
  v[0] = x;
  v[1] = y;
  v[2] = z;
}

void trajectory_start_position(int shape, double pos[3]) {
  if (shape == TRAJECTORY_TRIANGLE || shape == TRAJECTORY_RECTANGLE)
    set3(pos, -1.0, 0.0, 1.0);
  else
    set3(pos, 0.0, 0.0, 2.0);
}

/* The shapes below are the paper's validation trajectories; their sizes and speeds are part of
 * its definition (docs/model/paper-2022.md 7). Sample counts are per 48 Hz call, truncated as in
 * the code. */
#define SHAPE_RATE_HZ 48.0

/* Two unit circles centred at (+-1, 2), 1 m/s: 301 samples per circle from angle -pi to pi. */
static void lemniscate(long i, double sp[3]) {
  const long steps = (long)(2.0 * PI * SHAPE_RATE_HZ);
  const long k = i % steps;
  /* numpy.linspace: start + k step, with the last sample exactly at the end point */
  const double theta = k == steps - 1 ? PI : -PI + (double)k * (2.0 * PI / (double)(steps - 1));
  if (fmod((double)i / (double)steps, 2.0) <= 1.0)
    set3(sp, cos(theta) + 1.0, 0.0, sin(theta) + 2.0);
  else
    set3(sp, -cos(theta) - 1.0, 0.0, sin(theta) + 2.0);
}

/* The set point jumps between the ends of a 6 m line at z = 1 (the "speed" 5 gives 115 calls). */
static void line(long i, double sp[3]) {
  const long steps = (long)(2.0 * 6.0 / 5.0 * SHAPE_RATE_HZ);
  set3(sp, fmod((double)i / (double)steps, 2.0) <= 1.0 ? -3.0 : 3.0, 0.0, 1.0);
}

/* Equilateral triangle of side 2 from (-1, 1): moves along P1 -> P2 -> P3 -> P1 at 1 m/s. */
static void triangle(long i, double sp[3]) {
  const long steps = (long)(2.0 * 3.0 * SHAPE_RATE_HZ);
  const double edge_calls = (double)steps / 3.0;
  const double p1[2] = {-1.0, 1.0}, p2[2] = {1.0, 1.0};
  const double p3[2] = {p2[0] - cos(PI / 3.0) * 2.0, p2[1] + sin(PI / 3.0) * 2.0};
  const double k = (double)(i % steps);
  const double *from = p3, *to = p1;
  double along = k - 2.0 * edge_calls;
  if (k < edge_calls) {
    from = p1;
    to = p2;
    along = k;
  } else if (k < 2.0 * edge_calls) {
    from = p2;
    to = p3;
    along = k - edge_calls;
  }
  set3(sp, from[0] + (to[0] - from[0]) / edge_calls * along, 0.0,
       from[1] + (to[1] - from[1]) / edge_calls * along);
}

/* Square of side 2 with corners (-1, 1) .. (1, 3): the set point jumps to the next corner every
 * quarter (4 s) and holds it: (1, 1), (1, 3), (-1, 3), (-1, 1). */
static void rectangle(long i, double sp[3]) {
  const long steps = (long)(8.0 * 2.0 * SHAPE_RATE_HZ);
  const double k = (double)(i % steps), quarter = (double)steps / 4.0;
  if (k < quarter)
    set3(sp, 1.0, 0.0, 1.0);
  else if (k < 2.0 * quarter)
    set3(sp, 1.0, 0.0, 3.0);
  else if (k < 3.0 * quarter)
    set3(sp, -1.0, 0.0, 3.0);
  else
    set3(sp, -1.0, 0.0, 1.0);
}

void trajectory_setpoint(int shape, long index, double sp[3]) {
  switch (shape) {
  case TRAJECTORY_LINE:
    line(index, sp);
    break;
  case TRAJECTORY_TRIANGLE:
    triangle(index, sp);
    break;
  case TRAJECTORY_RECTANGLE:
    rectangle(index, sp);
    break;
  default:
    lemniscate(index, sp);
    break;
  }
}

double trajectory_force_to_pwm(const trajectory_params *p, double force_n) {
  const double a = 4.0 * p->ftp_c2, b = 4.0 * p->ftp_c1, c = p->ftp_c0 - force_n;
  const double discriminant = b * b - 4.0 * a * c;
  if (discriminant < 0.0) return NAN;
  return (-b + sqrt(discriminant)) / (2.0 * a);
}

static double clip(double v, double lo, double hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

void trajectory_step(const trajectory_params *p, trajectory_state *s, const double pos[3],
                     trajectory_command *out) {
  const double dt_s = 1.0 / p->rate_hz;
  const paper_pid_gains x_gains = {p->x_kp, p->x_ki, p->x_kd, dt_s, p->i_clip};
  const paper_pid_gains z_gains = {p->z_kp, p->z_ki, p->z_kd, dt_s, p->i_clip};

  trajectory_setpoint(p->shape, s->index, out->setpoint);
  s->index++;

  const double fz =
      p->mass_ff_kg * p->gravity + paper_pid_update(&z_gains, &s->pid_z, out->setpoint[2], pos[2]);
  const double fx = paper_pid_update(&x_gains, &s->pid_x, out->setpoint[0], pos[0]);
  /* single-argument atan, as in the paper: when Fz < 0 the pitch points the wrong way */
  const double pitch_deg = clip(-atan(fx / fz) * 180.0 / PI, -p->pitch_max_deg, p->pitch_max_deg);
  const double thrust_n = cos(pitch_deg * PI / 180.0) * fz;

  out->force_x_n = fx;
  out->force_z_n = fz;
  out->pitch_deg = pitch_deg;
  out->thrust_pwm = fz <= 0.0 ? p->pwm_fz_nonpositive
                              : clip(trajectory_force_to_pwm(p, thrust_n), p->pwm_min, p->pwm_max);
  out->attitude_deg[0] = 0.0;
  out->attitude_deg[1] = (p->pitch_sign < 0 ? -1.0 : 1.0) * pitch_deg;
  out->attitude_deg[2] = 0.0;
}
