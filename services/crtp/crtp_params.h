/* crtp_params: the settings of the CRTP object (section "crtp"); run.crazyflie_uri names the
 * link (cfs_run.h). */
#ifndef CRTP_PARAMS_H
#define CRTP_PARAMS_H

#include "cfs_param.h"

typedef struct {
  double rate_hz;           /* setpoints taken, pose published: one task at this rate */
  double stream_hz;         /* the setpoint resent at least this often (firmware keep-alive) */
  double max_send_hz;       /* no two packets closer than 1 / this */
  double log_period_ms;     /* period of the log blocks the Crazyflie streams */
  double max_tilt_deg;      /* |roll|, |pitch| of a setpoint sent */
  double max_yaw_rate_dps;  /* |yaw rate| of a setpoint sent */
  double thrust_max;        /* highest thrust sent, PWM */
  double connect_timeout_s; /* per request while connecting; no answer: refuse to fly */
  double watchdog_s;        /* no step from the DDS side for this long: zero thrust */
  double zero_thrust_s;     /* zero thrust streamed at the end before the stop setpoint */
  double data_timeout_s;    /* no log data for this long fails the step */
  double high_level;        /* 1: the Setpoint's target as high-level go_to, not legacy RPYT */
  double hl_go_to_s;        /* duration of each go_to (the planner's time to reach the target) */
  double ext_pos;           /* 0: none; 1: each mocap frame as the external position; 2: pose */
} crtp_params;

extern const cfs_param_table crtp_param_table;

#endif
