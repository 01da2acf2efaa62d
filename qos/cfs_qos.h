/* cfs_qos: every QoS cfsim uses, defined once (README "Topics"). Callers own the returned
 * dds_qos_t and free it with dds_delete_qos. */
#ifndef CFS_QOS_H
#define CFS_QOS_H

#include <dds/dds.h>

/* Per-tick data: reliable, keep-all, volatile; writer liveliness with the given lease. Every
 * endpoint carries its participant's name as user data (NULL: none): readers accept samples of a
 * topic only from the participant the time-master assigned it to, and a writer counts as its
 * readers only endpoints of named participants, so an observer cannot stand in for one that has
 * not matched yet. Readers get resource limits so a flooding writer cannot grow them without
 * bound. */
dds_qos_t *cfs_qos_data(double lease_s, const char *participant, int writer);
/* Control state that late joiners need (registration, start, grant, progress, stop, abort):
 * reliable, keep-last 1 per key, transient-local (durability service history set too). */
dds_qos_t *cfs_qos_control(double lease_s);

/* Write and send at once. The Cyclone configurations enable write batching (several samples
 * of one step leave in one packet, flushed by the runtime after each step's outputs); control
 * messages must not wait for a batch. */
static inline dds_return_t cfs_write_now(dds_entity_t writer, const void *sample) {
  dds_return_t rc = dds_write(writer, sample);
  if (rc >= 0) dds_write_flush(writer); /* void in Cyclone 0.10 */
  return rc;
}

#endif
