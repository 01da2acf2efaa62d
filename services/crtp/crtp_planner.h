/* crtp_planner: the high-level commander's planner as the firmware runs it (planner.c, pptraj.c
 * behaviour; cf2-firmware notes 11): piecewise 7th-degree polynomials in x, y, z and yaw
 * ("poly4d", the layout the trajectory memory holds), takeoff / land / go_to planned as one
 * piece with zero jerk at both ends, uploaded trajectories started from the memory, and the
 * state machine (idle, flying, landing, disabled) that decides whether the planner has a
 * setpoint. Floats, as the firmware computes them. Pure C, no I/O. */
#ifndef CRTP_PLANNER_H
#define CRTP_PLANNER_H

#include <stddef.h>
#include <stdint.h>

#define CRTP_PP_SIZE 8           /* coefficients per polynomial, ascending (c0 + c1 t + ...) */
#define CRTP_POLY4D_BYTES 132    /* 4 x 8 floats + the duration, as in the trajectory memory */
#define CRTP_TRAJ_MEMORY 4096    /* bytes of the trajectory memory */
#define CRTP_TRAJ_DEFINITIONS 31 /* trajectory ids */

typedef struct {
  float p[4][CRTP_PP_SIZE]; /* x, y, z [m], yaw [rad] */
  float duration_s;
} crtp_poly4d;

typedef struct {
  float pos[3], vel[3], acc[3], jerk[3], omega[3];
  float yaw; /* rad */
  int valid;
} crtp_traj_eval;

typedef struct {
  const uint8_t *memory; /* pieces: CRTP_POLY4D_BYTES each, little-endian floats */
  crtp_poly4d planned;   /* the one piece of a planned (takeoff, land, go_to) trajectory */
  int n_pieces, from_memory;
  float t_begin_s, timescale, shift[3], shift_yaw;
} crtp_piecewise;

/* A compressed trajectory in the trajectory memory (pptraj_compressed's layout, CRTP.md), flown
 * piece by piece: the current piece is decoded into a poly4d when the time reaches it. */
#define CRTP_COMP_NONE ((size_t)-1) /* no current piece: past the end */
typedef struct {
  const uint8_t *memory;
  size_t memory_len, start; /* start: offset of the start coordinates */
  float t_begin_s, duration_s, shift[3];
  size_t piece; /* offset of the current piece's header, or CRTP_COMP_NONE */
  float piece_t_begin_rel_s;
  crtp_poly4d poly; /* the current piece */
} crtp_compressed;

/* Loads the trajectory at offset (t_begin 0, no shift): -1 if its start coordinates do not fit
 * memory_len. Pieces that would run past the memory end it there. */
int crtp_compressed_load(crtp_compressed *c, const uint8_t *memory, size_t memory_len,
                         size_t offset);
/* At absolute time t; past the end it holds the last point at rest. */
crtp_traj_eval crtp_compressed_eval(crtp_compressed *c, float t_s);

enum { CRTP_PLAN_IDLE = 0, CRTP_PLAN_FLYING, CRTP_PLAN_LANDING, CRTP_PLAN_DISABLED };

typedef struct {
  int state, reversed, compressed;
  crtp_piecewise traj;
  crtp_compressed comp;
} crtp_planner;

/* Piece i of a trajectory (planned or read from the memory). */
void crtp_piece(const crtp_piecewise *t, int i, crtp_poly4d *out);
/* One piece at its own time t (s from its start). */
crtp_traj_eval crtp_poly4d_eval(const crtp_poly4d *p, float t_s);
/* The trajectory at absolute time t: past the end it holds the last point at rest. */
crtp_traj_eval crtp_piecewise_eval(const crtp_piecewise *t, float t_s, int reversed);

void crtp_planner_init(crtp_planner *p); /* idle, as at power-on */
/* The goal at t: invalid unless flying or landing (landing turns idle once finished). */
crtp_traj_eval crtp_planner_goal(crtp_planner *p, float t_s);
/* 0, or 1 when the state forbids it (takeoff when not idle, land while landing). */
int crtp_planner_takeoff(crtp_planner *p, const float pos[3], float yaw, float height,
                         float hover_yaw, float duration_s, float t_s);
int crtp_planner_land(crtp_planner *p, const float pos[3], float yaw, float height, float hover_yaw,
                      float duration_s, float t_s);
/* From an evaluated start (pos, vel, acc, yaw, omega.z) to a hover point. */
int crtp_planner_go_to_from(crtp_planner *p, const crtp_traj_eval *from, int relative, int linear,
                            const float hover[3], float hover_yaw, float duration_s, float t_s);
/* n pieces of the trajectory memory from offset (the caller checked they fit). */
int crtp_planner_start_trajectory(crtp_planner *p, const uint8_t *memory, int n_pieces,
                                  float timescale, int reversed, int relative_position,
                                  int relative_yaw, const float start_pos[3], float start_yaw,
                                  float t_s);

/* plan_spiral_from: from an evaluated start (its pos, vel and yaw; acc and omega are taken as
 * 0 by the caller, as the firmware does), a turn of angle (clamped to +-2 pi) around a centre
 * radius0 away (beside the vehicle, or ahead of it when sideways), ending radius1 from it and
 * ascent higher, in one zero-jerk piece. 0. */
int crtp_planner_spiral_from(crtp_planner *p, const crtp_traj_eval *from, int sideways,
                             int clockwise, float angle_rad, float radius0_m, float radius1_m,
                             float ascent_m, float duration_s, float t_s);
/* A compressed trajectory from the memory at offset (timescale 1, not reversed: the caller
 * refuses those as the firmware does); relative shifts it to start_pos. -1 if it does not fit. */
int crtp_planner_start_compressed(crtp_planner *p, const uint8_t *memory, size_t memory_len,
                                  size_t offset, int relative, const float start_pos[3], float t_s);

float crtp_normalize_radians(float a);

#endif
