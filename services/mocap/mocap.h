/* mocap: a motion-capture system as a sensor, pure C over plain structs (no DDS, no sockets).
 *
 * A frame is the true pose of a vehicle as the system reports it: the position plus the
 * system's origin offset (a room frame that is not cfsim's world) plus white Gaussian noise per
 * axis, and the attitude turned by a small random rotation (a rotation vector with Gaussian
 * components, in the world frame). The noise is a pure function of (seed, vehicle, frame
 * number): the same run gives the same frames in any process or order. With the defaults (no
 * offset, no noise) a frame is the truth.
 *
 * The frame datagram (what fakecf's --mocap sends and the mocap service's UDP source reads):
 * frame number u32, x y z f32 [m], qx qy qz qw f32, little-endian, 32 bytes. */
#ifndef MOCAP_H
#define MOCAP_H

#include <stddef.h>
#include <stdint.h>

#include "cfs_param.h"

typedef struct {
  double rate_hz;         /* frames per second */
  double noise_m;         /* position noise, standard deviation per axis */
  double noise_deg;       /* attitude noise, standard deviation per rotation-vector axis */
  double offset_m[3];     /* the system's reading of the world origin */
  double udp_port;        /* 0: the truth from the run's State; N: frames from 127.0.0.1:N */
  double frame_timeout_s; /* UDP source: no frame for this long fails the step */
} mocap_params;

extern const cfs_param_table mocap_param_table;
void mocap_params_default(mocap_params *p);

/* The frame number `frame` of vehicle `vehicle` seeing the true pose (pos_m, quat_xyzw). */
void mocap_measure(const mocap_params *p, uint64_t seed, uint32_t vehicle, uint64_t frame,
                   const double pos_m[3], const double quat_xyzw[4], double out_pos_m[3],
                   double out_quat_xyzw[4]);

#define MOCAP_FRAME_BYTES 32
void mocap_frame_encode(uint32_t frame, const double pos_m[3], const double quat_xyzw[4],
                        uint8_t out[MOCAP_FRAME_BYTES]);
/* 0, or -1 for a datagram that is not a frame (wrong length, a non-finite value). */
int mocap_frame_decode(const uint8_t *b, size_t len, uint32_t *frame, double pos_m[3],
                       double quat_xyzw[4]);

#endif
