/* crtp_session: the host side of a CRTP connection, without DDS: the log and param TOCs, the
 * log blocks of the pose and attitude, the gains read from the params, and the decoding of log
 * data into the latest pose. */
#ifndef CRTP_SESSION_H
#define CRTP_SESSION_H

#include <stdint.h>

#include "crtp.h"
#include "crtp_link.h"

/* The log variables, in the order of crtp_pose.v. */
enum {
  CRTP_V_X,
  CRTP_V_Y,
  CRTP_V_Z,
  CRTP_V_VX,
  CRTP_V_VY,
  CRTP_V_VZ,
  CRTP_V_ROLL,   /* deg */
  CRTP_V_PITCH,  /* deg, legacy: + = nose up */
  CRTP_V_YAW,    /* deg */
  CRTP_V_RROLL,  /* gyro, rad/s, body */
  CRTP_V_RPITCH, /* rad/s, negated (legacy) */
  CRTP_V_RYAW,
  CRTP_V_QX,
  CRTP_V_QY,
  CRTP_V_QZ,
  CRTP_V_QW,
  CRTP_N_VARS
};
#define CRTP_N_BLOCKS 3

/* "group.name" of variable i. */
const char *crtp_var_group(int i);
const char *crtp_var_name(int i);
/* Block of variable i. */
int crtp_var_block(int i);

typedef struct {
  double v[CRTP_N_VARS];
  unsigned blocks_seen; /* bit b: block b has delivered since the start */
  uint32_t timestamp_ms[CRTP_N_BLOCKS];
  uint64_t packets;
} crtp_pose;

#define CRTP_MAX_GAINS 32
/* A param found in the TOC by group and name: its id and type (found 0: not listed). */
typedef struct {
  const char *group, *name;
  int found;
  uint16_t id;
  uint8_t type;
} crtp_param_ref;

typedef struct {
  crtp_link *link;
  double timeout_s;
  crtp_toc_info log_toc, param_toc;
  uint16_t var_id[CRTP_N_VARS];
  uint8_t var_type[CRTP_N_VARS];
  int n_gains;
  char gain_name[CRTP_MAX_GAINS][2 * CRTP_NAME_LEN];
  double gain[CRTP_MAX_GAINS];
  crtp_pose pose;
  uint64_t bad_data, other_packets, resent;
  /* params written by name after connect, as the param TOC lists them */
  crtp_param_ref estimator;    /* stabilizer.estimator */
  crtp_param_ref kalman_reset; /* kalman.resetEstimation */
} crtp_session;

/* Connects: log TOC (every item), the variables above, param TOC and every gain (*_kp, *_ki,
 * *_kd, *_kff) read, then log blocks reset, created and started at period_ms, and waits for the
 * first data of every block. Each request is sent again every 100 ms until it is answered
 * within timeout_s. 0, or -1 with err saying which step did not answer or what was refused. */
int crtp_session_connect(crtp_session *s, crtp_link *link, double timeout_s, unsigned period_ms,
                         char *err, size_t errlen);

/* After connect: stabilizer.estimator written 2, the firmware's Kalman filter (the one of its
 * estimators that reads external positions, as cflib's motion-capture examples select it), then
 * kalman.resetEstimation written 1, each answer (the request back) awaited as every connect
 * request is. The reset matters when the Crazyflie already ran the Kalman filter (a switch
 * initialises it, writing the same estimator again does not): the filter starts from the first
 * frames, not from where an earlier flight left it; the firmware clears the flag itself.
 * 0, or -1 with err (no such param, no answer). */
int crtp_session_select_kalman(crtp_session *s, char *err, size_t errlen);

/* A packet from the Crazyflie: log data goes into s->pose (1), anything else is counted (0);
 * malformed log data returns -1 (counted). */
int crtp_session_take(crtp_session *s, const crtp_packet *p);

#endif
