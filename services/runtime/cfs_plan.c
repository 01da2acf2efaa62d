/* cfs_plan: the base clock, the topics and the checks of a run (see cfs_plan.h). */
#include "cfs_plan.h"

#include <inttypes.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "cfs_sched.h"

static int refuse(cfs_plan *plan, const char *blame, char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));

static int refuse(cfs_plan *plan, const char *blame, char *err, size_t errlen, const char *fmt,
                  ...) {
  snprintf(plan->blame, sizeof plan->blame, "%s", blame);
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err, errlen, fmt, ap);
  va_end(ap);
  return -1;
}

/* LCM of every rate, leaving out member `skip` (-1: none); 0 above the limit. */
static uint64_t rates_lcm(const cfs_plan_member *m, int n, uint32_t row_rate_hz, int skip) {
  uint64_t l = row_rate_hz;
  for (int i = 0; i < n; i++)
    for (int k = 0; k < m[i].n_rates && i != skip; k++)
      if (m[i].rates_hz[k] && (l = cfs_lcm(l, m[i].rates_hz[k], CFS_MAX_BASE_RATE_HZ)) == 0)
        return 0;
  return l;
}

static void rates_text(const cfs_plan_member *m, char *out, size_t outlen) {
  size_t used = 0;
  out[0] = '\0';
  for (int k = 0; k < m->n_rates && used < outlen; k++)
    used += (size_t)snprintf(out + used, outlen - used, "%s%u Hz", k ? ", " : "", m->rates_hz[k]);
  if (!used) snprintf(out, outlen, "none");
}

/* A base clock over the limit: blame the participant whose rates alone cause it. */
static int refuse_base_clock(const cfs_plan_member *m, int n, uint32_t row_rate_hz, cfs_plan *plan,
                             char *err, size_t errlen) {
  for (int i = 0; i < n; i++) {
    uint64_t others = rates_lcm(m, n, row_rate_hz, i);
    if (others == 0) continue;
    for (int k = 0; k < m[i].n_rates; k++) {
      uint32_t r = m[i].rates_hz[k];
      if (r == 0 || cfs_lcm(others, r, CFS_MAX_BASE_RATE_HZ) != 0) continue;
      return refuse(plan, m[i].name, err, errlen,
                    "participant '%s' declares a task rate of %u Hz that does not divide the "
                    "base clock: with the other rates (base clock %" PRIu64
                    " Hz) it would need a base clock above %u Hz; use a rate that divides %" PRIu64
                    " Hz",
                    m[i].name, r, others, CFS_MAX_BASE_RATE_HZ, others);
    }
  }
  char rates[400] = "";
  size_t used = 0;
  for (int i = 0; i < n && used < sizeof rates; i++) {
    char one[160];
    rates_text(&m[i], one, sizeof one);
    used += (size_t)snprintf(rates + used, sizeof rates - used, "%s%s: %s", i ? "; " : "",
                             m[i].name, one);
  }
  return refuse(plan, "", err, errlen,
                "the declared rates together (%s) need a base clock (their LCM with "
                "run.row_rate_hz = %u Hz) above %u Hz",
                rates, row_rate_hz, CFS_MAX_BASE_RATE_HZ);
}

static void add_thinned(cfs_topic_info *t, uint32_t k) {
  for (int i = 0; i < t->n_thinned; i++)
    if (t->thinned[i] == k) {
      t->thinned_readers[i]++;
      return;
    }
  if (t->n_thinned == CFS_MAX_THINNED) return; /* more rates than streams: read the topic */
  t->thinned[t->n_thinned] = k;
  t->thinned_readers[t->n_thinned++] = 1;
}

int cfs_plan_topic(const cfs_plan *plan, const char *topic) {
  for (int j = 0; j < plan->n_topics; j++)
    if (strcmp(plan->topics[j].topic, topic) == 0) return j;
  return -1;
}

/* Every topic once, from its one writer. */
static int plan_writes(const cfs_plan_member *m, int n, cfs_plan *plan, char *err, size_t errlen) {
  for (int i = 0; i < n; i++)
    for (int k = 0; k < m[i].n_writes; k++) {
      const cfs_plan_write *w = &m[i].writes[k];
      int j = cfs_plan_topic(plan, w->topic);
      if (j >= 0)
        return refuse(plan, m[i].name, err, errlen, "topic '%s' is written by both '%s' and '%s'",
                      w->topic, plan->topics[j].writer, m[i].name);
      if (plan->n_topics == CFS_MAX_TOPICS)
        return refuse(plan, "", err, errlen, "too many topics (at most %d)", CFS_MAX_TOPICS);
      if (w->rate_hz == 0 || plan->base_rate_hz % w->rate_hz)
        return refuse(plan, m[i].name, err, errlen, "topic '%s': bad rate %u Hz", w->topic,
                      w->rate_hz);
      cfs_topic_info *t = &plan->topics[plan->n_topics++];
      snprintf(t->topic, sizeof t->topic, "%s", w->topic);
      snprintf(t->type_name, sizeof t->type_name, "%s", w->type_name);
      snprintf(t->writer, sizeof t->writer, "%s", m[i].name);
      t->period_ticks = plan->base_rate_hz / w->rate_hz;
      t->writers = 1;
      t->log_stream = m[i].derived_streams;
    }
  return 0;
}

/* Who reads each topic, and at which thinning; every read topic must be written. */
static int plan_reads(const cfs_plan_member *m, int n, cfs_plan *plan, char *err, size_t errlen) {
  for (int j = 0; j < plan->n_topics; j++) {
    cfs_topic_info *t = &plan->topics[j];
    for (int i = 0; i < n; i++) {
      int reads = m[i].read_all, at = -1;
      for (int k = 0; k < m[i].n_reads && !reads; k++)
        if (strcmp(m[i].reads[k].topic, t->topic) == 0) reads = 1, at = k;
      t->readers += (uint32_t)reads;
      /* a reader at 1/k of the writer's rate gets a stream of every k-th sample, when the
       * writer writes such streams (another vendor's does not: its readers read the topic) */
      uint32_t thin =
          at < 0 ? 1 : cfs_thinning(t->period_ticks, plan->base_rate_hz, m[i].reads[at].rate_hz);
      if (thin > 1 && t->log_stream) add_thinned(t, thin);
    }
  }
  for (int i = 0; i < n; i++)
    for (int k = 0; k < m[i].n_reads; k++) {
      if (cfs_plan_topic(plan, m[i].reads[k].topic) >= 0) continue;
      char rates[160], written[400] = "";
      rates_text(&m[i], rates, sizeof rates);
      size_t used = 0;
      for (int w = 0; w < plan->n_topics && used < sizeof written; w++)
        used += (size_t)snprintf(written + used, sizeof written - used, "%s%s", w ? ", " : "",
                                 plan->topics[w].topic);
      return refuse(plan, m[i].name, err, errlen,
                    "participant '%s' (role %s, task rates %s) reads topic '%s', which no "
                    "participant writes (written: %s)",
                    m[i].name, m[i].role, rates, m[i].reads[k].topic, used ? written : "none");
    }
  return 0;
}

int cfs_plan_make(const cfs_plan_member *members, int n, uint32_t row_rate_hz, cfs_plan *plan,
                  char *err, size_t errlen) {
  memset(plan, 0, sizeof *plan);
  for (int i = 0; i < n; i++)
    for (int k = 0; k < members[i].n_rates; k++)
      if (members[i].rates_hz[k] > plan->fastest_hz) plan->fastest_hz = members[i].rates_hz[k];
  if (plan->fastest_hz == 0)
    return refuse(plan, "", err, errlen, "no participant declared a task rate");
  uint64_t base = rates_lcm(members, n, row_rate_hz, -1);
  if (base == 0) return refuse_base_clock(members, n, row_rate_hz, plan, err, errlen);
  plan->base_rate_hz = (uint32_t)base;
  if (plan_writes(members, n, plan, err, errlen) != 0) return -1;
  return plan_reads(members, n, plan, err, errlen);
}
