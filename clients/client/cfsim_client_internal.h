/* What the distributed client (cfsim_client.c) and the vector environment (cfsim_vec.c) share:
 * the same observation from a State and the same Setpoint from an action, so both fly the
 * same numbers. Not exported. */
#ifndef CFSIM_CLIENT_INTERNAL_H
#define CFSIM_CLIENT_INTERNAL_H

#include <stddef.h>

#include "cfsim.h"
#include "cfsim_client.h"

void cfsim_observe_state(const cfsim_State *s, cfsim_observation *o);

/* The Setpoint sample of an action for a vehicle at tick; 0, or -1 with why (NaN, range). */
int cfsim_setpoint_of_action(const cfsim_action *a, uint32_t vehicle, int64_t tick,
                             cfsim_Setpoint *sp, char *why, size_t whylen);

#endif
