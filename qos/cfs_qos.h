/* cfs_qos: every QoS cfsim uses, defined once (DESIGN.md section 4). Callers own the returned
 * dds_qos_t and free it with dds_delete_qos. */
#ifndef CFS_QOS_H
#define CFS_QOS_H

#include <dds/dds.h>

/* Per-tick data: reliable, keep-all, volatile; writer liveliness with the given lease. */
dds_qos_t *cfs_qos_data(double lease_s);
/* Control state that late joiners need (registration, start, grant, progress, stop, abort):
 * reliable, keep-last 1 per key, transient-local (durability service history set too). */
dds_qos_t *cfs_qos_control(double lease_s);

#endif
