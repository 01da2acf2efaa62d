/* What the distributed client (cfsim_client.c) and the vector environment (cfsim_vec.c) share:
 * the same observation from a State and the same Setpoint from an action, so both fly the
 * same numbers. Not exported. */
#ifndef CFSIM_CLIENT_INTERNAL_H
#define CFSIM_CLIENT_INTERNAL_H

#include <stddef.h>

#include "cfsim.h"
#include "cfsim_client.h"

void cfsim_observe_state(const cfsim_State *s, cfsim_observation *o);

/* The sample an action becomes at the run's action level (cfs_action_level, run.action):
 * a Setpoint on `setpoint` (attitude, rates) or a Motors on `motor_command` (motors). */
typedef union {
  cfsim_Setpoint setpoint;
  cfsim_Motors motors;
} cfsim_action_sample;

typedef struct {
  const char *topic, *type;
} cfsim_action_port;

/* The topic and type the client writes at level. */
cfsim_action_port cfsim_action_port_of(int level);

/* The sample of an action for a vehicle at tick at level; 0, or -1 with why (NaN, range). */
int cfsim_sample_of_action(int level, const cfsim_action *a, uint32_t vehicle, int64_t tick,
                           cfsim_action_sample *out, char *why, size_t whylen);

#endif
