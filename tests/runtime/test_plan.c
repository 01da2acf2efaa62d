/* cfs_plan: the base clock, the topics with their periods, writer and readers, the thinned
 * streams, and the refusals (a topic written twice, read but never written, a rate no base clock
 * admits), each naming the participant to blame.
 *
 * The members are the paper's chain, small: physics at 240 Hz, a controller at 100 Hz and a
 * client at 48 Hz; with run.row_rate_hz = 100 the base clock is LCM(240, 100, 48) = 1200 Hz,
 * so the periods are 5, 12 and 25 ticks. */
#include "runtime_test.h"

#include "cfs_plan.h"

static cfs_plan plan; /* large: not on the stack */
static char err[700];

static void member(cfs_plan_member *m, const char *name, const char *role, uint32_t rate_hz) {
  memset(m, 0, sizeof *m);
  snprintf(m->name, sizeof m->name, "%s", name);
  snprintf(m->role, sizeof m->role, "%s", role);
  m->rates_hz[m->n_rates++] = rate_hz;
  m->derived_streams = 1;
}

static void writes(cfs_plan_member *m, const char *topic, const char *type, uint32_t rate_hz) {
  cfs_plan_write *w = &m->writes[m->n_writes++];
  snprintf(w->topic, sizeof w->topic, "%s", topic);
  snprintf(w->type_name, sizeof w->type_name, "%s", type);
  w->rate_hz = rate_hz;
}

static void reads(cfs_plan_member *m, const char *topic, uint32_t rate_hz) {
  cfs_plan_read *r = &m->reads[m->n_reads++];
  snprintf(r->topic, sizeof r->topic, "%s", topic);
  r->rate_hz = rate_hz;
}

/* physics, controller, client (and a recorder reading everything when with_recorder). */
static int chain(cfs_plan_member *m, int with_recorder) {
  member(&m[0], "physics", "physics", 240);
  reads(&m[0], "motors", 240);
  writes(&m[0], "state", "State", 240);
  member(&m[1], "controller", "controller", 100);
  reads(&m[1], "state", 100);
  reads(&m[1], "setpoint", 100);
  writes(&m[1], "motors", "Motors", 100);
  member(&m[2], "policy", "policy", 48);
  reads(&m[2], "state", 48);
  writes(&m[2], "setpoint", "Setpoint", 48);
  if (!with_recorder) return 3;
  memset(&m[3], 0, sizeof m[3]);
  snprintf(m[3].name, sizeof m[3].name, "recorder");
  snprintf(m[3].role, sizeof m[3].role, "recorder");
  m[3].rates_hz[m[3].n_rates++] = 0; /* follows the base rate */
  m[3].read_all = 1;
  return 4;
}

static const cfs_topic_info *topic(const char *name) {
  int j = cfs_plan_topic(&plan, name);
  assert_true(j >= 0);
  return &plan.topics[j];
}

static void test_chain(void **state) {
  (void)state;
  cfs_plan_member m[4];
  int n = chain(m, 0);
  assert_int_equal(cfs_plan_make(m, n, 100, &plan, err, sizeof err), 0);
  assert_int_equal(plan.base_rate_hz, 1200);
  assert_int_equal(plan.fastest_hz, 240);
  assert_int_equal(plan.n_topics, 3);
  /* member order, then write order */
  assert_string_equal(plan.topics[0].topic, "state");
  assert_string_equal(plan.topics[1].topic, "motors");
  assert_string_equal(plan.topics[2].topic, "setpoint");
  const cfs_topic_info *st = topic("state");
  assert_string_equal(st->type_name, "State");
  assert_string_equal(st->writer, "physics");
  assert_int_equal(st->period_ticks, 5);
  assert_int_equal(st->writers, 1);
  assert_int_equal(st->readers, 2); /* controller and policy */
  assert_int_equal(topic("motors")->period_ticks, 12);
  assert_int_equal(topic("motors")->readers, 1);
  assert_int_equal(topic("setpoint")->period_ticks, 25);
  assert_int_equal(cfs_plan_topic(&plan, "wind"), -1);
}

/* The 48 Hz client takes every 5th state (240 / 48); the 100 Hz controller cannot thin 240 Hz. */
static void test_thinned_streams(void **state) {
  (void)state;
  cfs_plan_member m[4];
  int n = chain(m, 0);
  assert_int_equal(cfs_plan_make(m, n, 100, &plan, err, sizeof err), 0);
  const cfs_topic_info *st = topic("state");
  assert_int_equal(st->log_stream, 1);
  assert_int_equal(st->n_thinned, 1);
  assert_int_equal(st->thinned[0], 5);
  assert_int_equal(st->thinned_readers[0], 1);
  assert_int_equal(topic("motors")->n_thinned, 0);
  /* a writer without derived streams (another vendor's program): its readers read the topic */
  m[0].derived_streams = 0;
  assert_int_equal(cfs_plan_make(m, n, 100, &plan, err, sizeof err), 0);
  assert_int_equal(topic("state")->log_stream, 0);
  assert_int_equal(topic("state")->n_thinned, 0);
}

/* The recorder declares rate 0 and reads "*": it counts as a reader of every topic. */
static void test_read_all(void **state) {
  (void)state;
  cfs_plan_member m[4];
  int n = chain(m, 1);
  assert_int_equal(cfs_plan_make(m, n, 100, &plan, err, sizeof err), 0);
  assert_int_equal(plan.base_rate_hz, 1200);
  assert_int_equal(topic("state")->readers, 3);
  assert_int_equal(topic("motors")->readers, 2);
  assert_int_equal(topic("setpoint")->readers, 2);
}

/* run.row_rate_hz is part of the base clock. */
static void test_row_rate(void **state) {
  (void)state;
  cfs_plan_member m[1];
  member(&m[0], "physics", "physics", 240);
  writes(&m[0], "state", "State", 240);
  assert_int_equal(cfs_plan_make(m, 1, 240, &plan, err, sizeof err), 0);
  assert_int_equal(plan.base_rate_hz, 240);
  assert_int_equal(cfs_plan_make(m, 1, 7, &plan, err, sizeof err), 0);
  assert_int_equal(plan.base_rate_hz, 1680);
  assert_int_equal(topic("state")->period_ticks, 7);
}

static void test_written_twice(void **state) {
  (void)state;
  cfs_plan_member m[4];
  int n = chain(m, 0);
  writes(&m[2], "state", "State", 48);
  assert_int_equal(cfs_plan_make(m, n, 100, &plan, err, sizeof err), -1);
  assert_string_equal(err, "topic 'state' is written by both 'physics' and 'policy'");
  assert_string_equal(plan.blame, "policy");
}

static void test_read_never_written(void **state) {
  (void)state;
  cfs_plan_member m[4];
  int n = chain(m, 0);
  reads(&m[1], "wind", 100);
  assert_int_equal(cfs_plan_make(m, n, 100, &plan, err, sizeof err), -1);
  assert_string_equal(err, "participant 'controller' (role controller, task rates 100 Hz) reads "
                           "topic 'wind', which no participant writes (written: state, motors, "
                           "setpoint)");
  assert_string_equal(plan.blame, "controller");
}

/* 999983 Hz beside the others needs a base clock above 1 MHz: its participant is named, with
 * the base clock the others make. 239 Hz beside 240 Hz only raises it, to 57360 Hz x 5. */
static void test_base_clock_limit(void **state) {
  (void)state;
  cfs_plan_member m[4];
  int n = chain(m, 0);
  m[2].rates_hz[m[2].n_rates++] = 999983;
  assert_int_equal(cfs_plan_make(m, n, 100, &plan, err, sizeof err), -1);
  assert_contains(err, "participant 'policy' declares a task rate of 999983 Hz that does not "
                       "divide the base clock: with the other rates (base clock 1200 Hz)");
  assert_string_equal(plan.blame, "policy");
  n = chain(m, 0);
  m[2].rates_hz[0] = 239;
  m[2].writes[0].rate_hz = 239;
  assert_int_equal(cfs_plan_make(m, n, 100, &plan, err, sizeof err), 0);
  assert_int_equal(plan.base_rate_hz, 286800); /* LCM(240, 100, 239) */
  assert_int_equal(topic("setpoint")->period_ticks, 1200);
}

/* Each rate fits beside the others' but one participant's two rates together do not: it is not
 * one rate's fault, so the run as a whole is named. */
static void test_base_clock_shared_blame(void **state) {
  (void)state;
  cfs_plan_member m[1];
  member(&m[0], "a", "a", 997);
  m[0].rates_hz[m[0].n_rates++] = 991;
  assert_int_equal(cfs_plan_make(m, 1, 983, &plan, err, sizeof err), -1);
  assert_contains(err, "the declared rates together (a: 997 Hz, 991 Hz) need a base clock");
  assert_contains(err, "run.row_rate_hz = 983 Hz");
  assert_string_equal(plan.blame, "");
}

/* A topic written at a rate that is not one of the base clock's divisors. */
static void test_bad_write_rate(void **state) {
  (void)state;
  cfs_plan_member m[1];
  member(&m[0], "physics", "physics", 240);
  writes(&m[0], "state", "State", 7);
  assert_int_equal(cfs_plan_make(m, 1, 240, &plan, err, sizeof err), -1);
  assert_string_equal(err, "topic 'state': bad rate 7 Hz");
  assert_string_equal(plan.blame, "physics");
  m[0].writes[0].rate_hz = 0;
  assert_int_equal(cfs_plan_make(m, 1, 240, &plan, err, sizeof err), -1);
  assert_string_equal(err, "topic 'state': bad rate 0 Hz");
}

static void test_no_rate(void **state) {
  (void)state;
  cfs_plan_member m[1];
  memset(m, 0, sizeof m);
  snprintf(m[0].name, sizeof m[0].name, "recorder");
  m[0].read_all = 1;
  assert_int_equal(cfs_plan_make(m, 1, 100, &plan, err, sizeof err), -1);
  assert_string_equal(err, "no participant declared a task rate");
  assert_int_equal(cfs_plan_make(m, 0, 100, &plan, err, sizeof err), -1);
}

static void test_too_many_topics(void **state) {
  (void)state;
  static cfs_plan_member m[2];
  member(&m[0], "a", "a", 100);
  member(&m[1], "b", "b", 100);
  for (int k = 0; k < CFS_MAX_TOPICS; k++) {
    char name[16];
    snprintf(name, sizeof name, "t%d", k);
    writes(&m[k % 2], name, "Scalar", 100);
  }
  assert_int_equal(cfs_plan_make(m, 2, 100, &plan, err, sizeof err), 0);
  assert_int_equal(plan.n_topics, CFS_MAX_TOPICS);
  m[1].n_writes--; /* room for one more, written by a */
  writes(&m[0], "extra", "Scalar", 100);
  writes(&m[1], "t31", "Scalar", 100);
  assert_int_equal(cfs_plan_make(m, 2, 100, &plan, err, sizeof err), -1);
  assert_contains(err, "too many topics");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_chain),
      cmocka_unit_test(test_thinned_streams),
      cmocka_unit_test(test_read_all),
      cmocka_unit_test(test_row_rate),
      cmocka_unit_test(test_written_twice),
      cmocka_unit_test(test_read_never_written),
      cmocka_unit_test(test_base_clock_limit),
      cmocka_unit_test(test_base_clock_shared_blame),
      cmocka_unit_test(test_bad_write_rate),
      cmocka_unit_test(test_no_rate),
      cmocka_unit_test(test_too_many_topics),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
