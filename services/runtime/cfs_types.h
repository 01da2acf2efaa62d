/* cfs_types: the per-tick data types of cfsim.idl, described for generic code (the runtime,
 * the recorder, the log): size, DDS descriptor, where vehicle and tick live, named fields. */
#ifndef CFS_TYPES_H
#define CFS_TYPES_H

#include <stddef.h>
#include <stdint.h>

#include "cfsim.h"

typedef struct {
  const char *name; /* field name in the log, as in the IDL */
  size_t offset;
  int count;       /* number of doubles */
  double min, max; /* documented range of every value; outside it a sample is refused */
} cfs_field_desc;

typedef struct {
  const char *name; /* IDL type name without module: "State" */
  const dds_topic_descriptor_t *desc;
  size_t size;
  size_t vehicle_offset; /* uint32 */
  size_t tick_offset;    /* int64 */
  const cfs_field_desc *fields;
  int n_fields;
} cfs_type_info;

/* Look a type up by name; NULL if unknown. */
const cfs_type_info *cfs_type_find(const char *name);
/* All per-tick data types, for iteration; *n receives the count. */
const cfs_type_info *cfs_types_all(int *n);

static inline uint32_t cfs_sample_vehicle(const cfs_type_info *t, const void *s) {
  return *(const uint32_t *)((const char *)s + t->vehicle_offset);
}
static inline int64_t cfs_sample_tick(const cfs_type_info *t, const void *s) {
  return *(const int64_t *)((const char *)s + t->tick_offset);
}
static inline void cfs_sample_stamp(const cfs_type_info *t, void *s, uint32_t vehicle,
                                    int64_t tick) {
  *(uint32_t *)((char *)s + t->vehicle_offset) = vehicle;
  *(int64_t *)((char *)s + t->tick_offset) = tick;
}

/* 0 if every value is finite and within its field's range; else -1 with why naming the field,
 * the index and the value. */
int cfs_sample_check(const cfs_type_info *t, const void *sample, char *why, size_t whylen);
/* How many values are NaN, infinite or out of their field's range; why describes the first. */
int cfs_sample_count_invalid(const cfs_type_info *t, const void *sample, char *why, size_t whylen);

#endif
