#include "cfs_qos.h"

#include <string.h>

static void liveliness(dds_qos_t *q, double lease_s) {
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, (dds_duration_t)(lease_s * 1e9));
}

/* Samples a reader may hold untaken: far above what lockstep lets a producer run ahead (one
 * window of 32 steps for 64 vehicles is 2048), far below what would exhaust memory. */
#define CFS_READER_MAX_SAMPLES 65536

dds_qos_t *cfs_qos_data(double lease_s, const char *participant, int writer) {
  dds_qos_t *q = dds_create_qos();
  /* a data writer never blocks in dds_write: with a full history it returns a timeout, and
   * the runtime waits for acknowledgements itself, off Cyclone's receive thread
   * (cfs_node_try_write) */
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, writer ? 0 : DDS_SECS(10));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  liveliness(q, lease_s);
  if (participant) dds_qset_userdata(q, participant, strlen(participant));
  if (!writer)
    dds_qset_resource_limits(q, CFS_READER_MAX_SAMPLES, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  return q;
}

dds_qos_t *cfs_qos_control(double lease_s) {
  dds_qos_t *q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, 1, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  liveliness(q, lease_s);
  return q;
}
