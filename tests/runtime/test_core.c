/* cfs_core, the one executor core: data order within a tick, the tick-0 samples, the periods,
 * and resuming exactly where a driver's read or write stopped (the DDS callback stops at a
 * sample not there yet or at a full writer history: the step must not run twice, nor an output
 * be published twice). Also the stop before a task (the vector environment's observation), a
 * cycle, a task without a rate and an invalid output, each named (which rates fit the base clock
 * is the plan's rule: tests/runtime/test_plan.c).
 *
 * Two toy participants over Scalar topics, declared in the order a, b:
 *   a (100 Hz) reads y, writes x one period ahead: x(t + P) = y(t) + 10, x(0) = 1 (initial)
 *   b (100 Hz) reads x, writes y at once:          y(t) = x(t) * 2
 * so b runs before a at every tick although a is declared first. Base clock 200 Hz: P = 2. */
#include "runtime_test.h"

#include <math.h>

#include "cfs_core.h"
#include "cfsim.h"

#define MAX_STAMP 64
enum { X, Y };

typedef struct {
  int steps;  /* step calls */
  double bad; /* a's output, when it is to be invalid */
} toy_self;

typedef struct {
  double value[2][MAX_STAMP]; /* per topic, per stamp */
  int written[2][MAX_STAMP];
  cfsim_Scalar in[2]; /* what a read hands the step */
  int later_at;       /* a read at this tick says CFS_CORE_LATER once (-1: never) */
  int block_at;       /* a write at this tick stops with 3 once (-1: never) */
  int writes;
  char trace[512];
} toy_drv;

static void trace(toy_drv *d, const char *what, const cfs_core_task *ct, int64_t tick) {
  size_t n = strlen(d->trace);
  snprintf(d->trace + n, sizeof d->trace - n, "%s%s %s@%lld", n ? ", " : "", what, ct->t->name,
           (long long)tick);
}

static int toy_read(void *drv, cfs_core_task *ct, int i, int64_t tick, char *err, size_t errlen) {
  toy_drv *d = drv;
  int topic = ct->in_port[i];
  if (tick == d->later_at) {
    d->later_at = -1;
    trace(d, "later", ct, tick);
    return CFS_CORE_LATER;
  }
  if (!d->written[topic][tick]) {
    snprintf(err, errlen, "nothing at %lld", (long long)tick);
    return -1;
  }
  memset(&d->in[topic], 0, sizeof d->in[topic]);
  d->in[topic].value[0] = d->value[topic][tick];
  ct->in[i] = &d->in[topic];
  return 0;
}

static int toy_write(void *drv, cfs_core_task *ct, int o, int64_t stamp, char *err, size_t errlen) {
  (void)err, (void)errlen;
  toy_drv *d = drv;
  if (stamp == d->block_at) {
    d->block_at = -1;
    trace(d, "blocked", ct, stamp);
    return 3;
  }
  int topic = ct->out_port[o];
  assert_false(d->written[topic][stamp]); /* never published twice */
  d->value[topic][stamp] = ((const cfsim_Scalar *)ct->out[o])->value[0];
  d->written[topic][stamp] = 1;
  d->writes++;
  trace(d, "wrote", ct, stamp);
  return 0;
}

static const cfs_core_io toy_io = {toy_read, toy_write};

static int a_step(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                  char *err, size_t errlen) {
  (void)ctx, (void)err, (void)errlen;
  toy_self *s = self;
  s->steps++;
  ((cfsim_Scalar *)out[0])->value[0] =
      s->bad != 0 ? s->bad : ((const cfsim_Scalar *)in[0])->value[0] + 10;
  return 0;
}

static int a_initial(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                     char *err, size_t errlen) {
  (void)self, (void)ctx, (void)in, (void)err, (void)errlen;
  ((cfsim_Scalar *)out[0])->value[0] = 1;
  return 0;
}

static int b_step(void *self, const cfs_step_ctx *ctx, const void *const *in, void *const *out,
                  char *err, size_t errlen) {
  (void)err, (void)errlen;
  toy_self *s = self;
  s->steps++;
  assert_int_equal(ctx->index, ctx->tick / 2);
  assert_ptr_equal(ctx->task_ctx, &s->steps); /* the task's own context pointer */
  ((cfsim_Scalar *)out[0])->value[0] = ((const cfsim_Scalar *)in[0])->value[0] * 2;
  return 0;
}

typedef struct {
  cfs_participant parts[2];
  toy_self self[2];
  toy_drv drv;
  cfs_core core;
  char err[512];
} fixture;

static void toys(fixture *f, int b_offset) {
  memset(f, 0, sizeof *f);
  f->drv.later_at = f->drv.block_at = -1;
  cfs_participant *a = &f->parts[0], *b = &f->parts[1];
  snprintf(a->name, sizeof a->name, "a");
  snprintf(b->name, sizeof b->name, "b");
  a->self = &f->self[0];
  b->self = &f->self[1];
  a->n_tasks = b->n_tasks = 1;
  a->tasks[0] = (cfs_task){.name = "a",
                           .rate_hz = 100,
                           .n_in = 1,
                           .in = {{"y", "Scalar", 0}},
                           .n_out = 1,
                           .out = {{"x", "Scalar", 1}},
                           .step = a_step,
                           .initial = a_initial};
  b->tasks[0] = (cfs_task){.name = "b",
                           .rate_hz = 100,
                           .n_in = 1,
                           .in = {{"x", "Scalar", 0}},
                           .n_out = 1,
                           .out = {{"y", "Scalar", b_offset}},
                           .step = b_step,
                           .task_ctx = &f->self[1].steps};
}

/* init and start at 200 Hz with the ports wired to the toy topics */
static void start(fixture *f) {
  assert_int_equal(cfs_core_init(&f->core, f->parts, 2, 1, f->err, sizeof f->err), 0);
  f->core.tasks[0].in_port[0] = Y;
  f->core.tasks[0].out_port[0] = X;
  f->core.tasks[1].in_port[0] = X;
  f->core.tasks[1].out_port[0] = Y;
  cfs_core_start(&f->core, 200);
}

static void test_data_order_and_values(void **state) {
  (void)state;
  static fixture f;
  toys(&f, 0);
  start(&f);
  assert_int_equal(f.core.n_tasks, 2);
  assert_int_equal(f.core.order[0], 1); /* b reads x, a waits for b's y */
  assert_int_equal(f.core.order[1], 0);
  assert_int_equal(cfs_core_task_index(&f.core, &f.parts[1], 0), 1);
  assert_int_equal(cfs_core_initial(&f.core, &toy_io, &f.drv, f.err, sizeof f.err), 0);
  for (int64_t tick = cfs_core_next_tick(&f.core); tick <= 4; tick = cfs_core_next_tick(&f.core))
    assert_int_equal(cfs_core_step(&f.core, tick, -1, &toy_io, &f.drv, f.err, sizeof f.err), 0);
  assert_string_equal(f.drv.trace, "wrote a@0, wrote b@0, wrote a@2, wrote b@2, wrote a@4, "
                                   "wrote b@4, wrote a@6");
  /* x(0) = 1, y = 2x, x(t + 2) = y(t) + 10 */
  assert_true(f.drv.value[Y][0] == 2 && f.drv.value[X][2] == 12 && f.drv.value[Y][2] == 24);
  assert_true(f.drv.value[X][6] == 78);
  assert_int_equal(f.core.steps, 6);
  assert_int_equal(cfs_core_next_tick(&f.core), 6);
  cfs_core_free(&f.core);
}

/* A sample not there yet: the core stops before the step and later goes on from that read. */
static void test_resume_after_later(void **state) {
  (void)state;
  static fixture f;
  toys(&f, 0);
  start(&f);
  assert_int_equal(cfs_core_initial(&f.core, &toy_io, &f.drv, f.err, sizeof f.err), 0);
  assert_int_equal(cfs_core_step(&f.core, 0, -1, &toy_io, &f.drv, f.err, sizeof f.err), 0);
  f.drv.later_at = 2;
  assert_int_equal(cfs_core_step(&f.core, 2, -1, &toy_io, &f.drv, f.err, sizeof f.err),
                   CFS_CORE_LATER);
  assert_int_equal(f.self[0].steps + f.self[1].steps, 2);
  assert_int_equal(cfs_core_next_tick(&f.core), 2);
  assert_int_equal(cfs_core_step(&f.core, 2, -1, &toy_io, &f.drv, f.err, sizeof f.err), 0);
  assert_int_equal(f.self[0].steps, 2);
  assert_int_equal(f.self[1].steps, 2);
  assert_true(f.drv.value[X][4] == 34);
  cfs_core_free(&f.core);
}

/* A write that cannot go out now (a full history on the DDS callback): the step ran once, its
 * publish is pending, and the next call finishes it without stepping again. */
static void test_resume_after_blocked_write(void **state) {
  (void)state;
  static fixture f;
  toys(&f, 0);
  start(&f);
  assert_int_equal(cfs_core_initial(&f.core, &toy_io, &f.drv, f.err, sizeof f.err), 0);
  f.drv.block_at = 2; /* a's output of tick 0, stamped 2 */
  assert_int_equal(cfs_core_step(&f.core, 0, -1, &toy_io, &f.drv, f.err, sizeof f.err), 3);
  assert_int_equal(f.core.publishing, 0);
  assert_int_equal(f.self[0].steps, 1);
  assert_int_equal(f.core.steps, 1); /* b's step; a's counts once its output is out */
  assert_int_equal(cfs_core_next_tick(&f.core), 0);
  assert_int_equal(cfs_core_finish_publish(&f.core, &toy_io, &f.drv, f.err, sizeof f.err), 0);
  assert_int_equal(f.core.publishing, -1);
  assert_int_equal(f.self[0].steps, 1);
  assert_int_equal(cfs_core_next_tick(&f.core), 2);
  /* the same through cfs_core_step, which finishes a pending publish first */
  f.drv.block_at = 4;
  assert_int_equal(cfs_core_step(&f.core, 2, -1, &toy_io, &f.drv, f.err, sizeof f.err), 3);
  assert_int_equal(cfs_core_step(&f.core, 2, -1, &toy_io, &f.drv, f.err, sizeof f.err), 0);
  assert_int_equal(f.self[0].steps, 2);
  assert_int_equal(f.self[1].steps, 2);
  assert_true(f.drv.value[X][4] == 34);
  assert_string_equal(f.drv.trace, "wrote a@0, wrote b@0, blocked a@2, wrote a@2, wrote b@2, "
                                   "blocked a@4, wrote a@4");
  cfs_core_free(&f.core);
}

/* Stopping before a task: what it will read is there, it has not run, and it runs next. */
static void test_stop_before_task(void **state) {
  (void)state;
  static fixture f;
  toys(&f, 0);
  start(&f);
  assert_int_equal(cfs_core_initial(&f.core, &toy_io, &f.drv, f.err, sizeof f.err), 0);
  assert_int_equal(cfs_core_step(&f.core, 0, 0, &toy_io, &f.drv, f.err, sizeof f.err),
                   CFS_CORE_STOPPED);
  assert_int_equal(f.self[1].steps, 1);
  assert_int_equal(f.self[0].steps, 0);
  assert_true(f.drv.written[Y][0]);
  assert_int_equal(cfs_core_step(&f.core, 0, -1, &toy_io, &f.drv, f.err, sizeof f.err), 0);
  assert_int_equal(f.self[0].steps, 1);
  assert_int_equal(f.self[1].steps, 1);
  cfs_core_free(&f.core);
}

static void test_cycle_refused(void **state) {
  (void)state;
  static fixture f;
  toys(&f, 0);
  f.parts[0].tasks[0].out[0].offset_periods = 0; /* a and b now wait for each other */
  assert_int_equal(cfs_core_init(&f.core, f.parts, 2, 1, f.err, sizeof f.err), -1);
  assert_contains(f.err, "a cycle");
  cfs_core_free(&f.core);
}

/* A task of 0 Hz has no period: refused before any base clock divides by it. */
static void test_rate_zero_refused(void **state) {
  (void)state;
  static fixture f;
  toys(&f, 0);
  f.parts[1].tasks[0].rate_hz = 0;
  assert_int_equal(cfs_core_init(&f.core, f.parts, 2, 1, f.err, sizeof f.err), -1);
  assert_string_equal(
      f.err, "participant 'b' (task b): a task rate of 0 Hz; it needs one of at least 1 Hz");
  cfs_core_free(&f.core);
}

static void test_invalid_output_named(void **state) {
  (void)state;
  static fixture f;
  toys(&f, 0);
  start(&f);
  assert_int_equal(cfs_core_initial(&f.core, &toy_io, &f.drv, f.err, sizeof f.err), 0);
  f.self[0].bad = NAN;
  assert_int_equal(cfs_core_step(&f.core, 0, -1, &toy_io, &f.drv, f.err, sizeof f.err), -1);
  assert_contains(f.err, "participant 'a' (task a) produced 1 invalid value at tick 0: topic 'x'");
  assert_false(f.drv.written[X][2]); /* nothing of it was published */
  cfs_core_free(&f.core);
}

static void test_unknown_type_named(void **state) {
  (void)state;
  static fixture f;
  toys(&f, 0);
  f.parts[1].tasks[0].out[0].type = "Wind";
  assert_int_equal(cfs_core_init(&f.core, f.parts, 2, 1, f.err, sizeof f.err), -1);
  assert_string_equal(f.err, "participant 'b' (task b): topic 'y' has unknown type 'Wind'");
  cfs_core_free(&f.core);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_data_order_and_values),
      cmocka_unit_test(test_resume_after_later),
      cmocka_unit_test(test_resume_after_blocked_write),
      cmocka_unit_test(test_stop_before_task),
      cmocka_unit_test(test_cycle_refused),
      cmocka_unit_test(test_rate_zero_refused),
      cmocka_unit_test(test_invalid_output_named),
      cmocka_unit_test(test_unknown_type_named),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
