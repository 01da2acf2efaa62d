/* cfsim/sdk.h: everything a participant written against the cfsim SDK needs.
 *
 *   #include <cfsim/sdk.h>
 *
 * (Not cfsim/cfsim.h: that name is the IDL-generated header of the data types, which the
 * runtime headers include as "cfsim.h".) See sdk/README.md for a complete example. */
#ifndef CFSIM_SDK_H
#define CFSIM_SDK_H

#include "cfsim_version.h"

#include "cfsim.h"           /* IDL data types: cfsim_State, cfsim_Imu, cfsim_Motors, ... */
#include "cfs_cli.h"         /* the command line participant programs share */
#include "cfs_log.h"         /* run log reader and writer */
#include "cfs_param.h"       /* parameter tables */
#include "cfs_participant.h" /* cfs_participant, cfs_task, cfs_port, cfs_service_main */
#include "cfs_run.h"         /* run parameters, exit codes */
#include "cfs_scenario.h"    /* scenarios, cfs_scenario_apply */
#include "cfs_services.h"    /* built-in services and the helpers their adapters share */
#include "cfs_units.h"       /* degree/radian factors */

#endif
