/* cfs_plan: a run's schedule from what its participants declare, with no DDS.
 *
 * Every participant declares its task rates, the topics it writes (with the rate of the task
 * that writes each) and the topics it reads (with the rate it reads them at). The plan is the
 * base clock (the LCM of every rate and run.row_rate_hz, at most CFS_MAX_BASE_RATE_HZ of
 * cfs_sched.h), and per topic its period in ticks, its one writer and how many participants read
 * it, and the thinned streams its slower readers take. It refuses a topic written twice, a topic
 * read but never written, a rate that no admissible base clock is a multiple of, naming the
 * participant.
 *
 * The time-master plans the Start it publishes with it; the fused runner and the vector
 * environment plan their runs with it, so the rules and their messages exist once. */
#ifndef CFS_PLAN_H
#define CFS_PLAN_H

#include <stddef.h>
#include <stdint.h>

#define CFS_MAX_TOPICS 32
#define CFS_MAX_THINNED 4 /* thinned streams per topic */
#define CFS_PLAN_MAX_RATES 16

/* One topic of the plan (what Start tells every participant about it). */
typedef struct {
  char topic[64];
  char type_name[32];
  char writer[64];
  int64_t period_ticks;
  uint32_t writers, readers;
  /* its writer is a cfsim runtime participant (Registration derived_streams): it sends the
   * topic on a log stream too when the run records (cfs_node_add_log_reader), and on the
   * thinned streams below */
  int log_stream;
  /* thinned streams <topic>_every<k> (cfs_thinning) and how many participants read each */
  uint32_t thinned[CFS_MAX_THINNED], thinned_readers[CFS_MAX_THINNED];
  int n_thinned;
} cfs_topic_info;

typedef struct {
  char topic[64];
  char type_name[32];
  uint32_t rate_hz; /* of the task that writes it */
} cfs_plan_write;

typedef struct {
  char topic[64];
  uint32_t rate_hz; /* the rate it is read at; 0: every sample */
} cfs_plan_read;

/* What one participant declares (its Registration, or its tasks in one process). */
typedef struct {
  char name[64];
  char role[32];
  uint32_t rates_hz[CFS_PLAN_MAX_RATES]; /* task rates; 0: follows the base rate */
  int n_rates;
  cfs_plan_read reads[CFS_MAX_TOPICS];
  int n_reads;
  int read_all; /* reads every data topic (the recorder) */
  cfs_plan_write writes[CFS_MAX_TOPICS];
  int n_writes;
  int derived_streams; /* its writes have log and thinned streams (a cfsim runtime participant) */
} cfs_plan_member;

typedef struct {
  uint32_t base_rate_hz;
  uint32_t fastest_hz; /* the fastest task rate */
  int n_topics;
  cfs_topic_info topics[CFS_MAX_TOPICS]; /* in member order, then each member's write order */
  char blame[64]; /* after a refusal: the participant it names ("": the run as a whole) */
} cfs_plan;

/* Plans members[0..n) with run.row_rate_hz. 0, or -1 with err (and plan->blame). */
int cfs_plan_make(const cfs_plan_member *members, int n, uint32_t row_rate_hz, cfs_plan *plan,
                  char *err, size_t errlen);

/* Index of topic in the plan, or -1. */
int cfs_plan_topic(const cfs_plan *plan, const char *topic);

#endif
