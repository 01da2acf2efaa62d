/* cfsim-check: `./cfsim check RUN --against GOLDEN`, a golden-log check for CI.
 *
 * Compares two run logs (a run directory's run.cbor, or a .cbor file) header by header and
 * sample by sample, field by field. Values must be bit-identical unless a tolerance names
 * them: --tolerance KEY=ABS accepts |run - golden| <= ABS for every value of
 *   topic.field   that field of that topic   (state.pos_m=1e-9)
 *   field         that field in every topic  (rpy_deg=1e-6)
 * and topic.field wins over field. Samples are compared in log order (a lockstep run writes
 * them in a deterministic order), so the first difference is the first divergence in time.
 *
 * --ignore-param KEY notes a parameter expected to differ instead of failing on it. A parameter
 * present in one log only (one side was made before the parameter existed) is equal when its
 * value there is the parameter's default: noted, not a mismatch, so adding a parameter does not
 * break golden logs.
 *
 * Exit status: 0 the logs match, 1 they differ (the first divergence and every header
 * difference are printed), 2 usage error or a log that cannot be read (missing, corrupt, cut
 * short). */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cfs_log.h"
#include "cfs_registry.h"
#include "cfs_version.h"

#define ME "cfsim-check"

enum { CHECK_MATCH = 0, CHECK_MISMATCH = 1, CHECK_BAD_INPUT = 2 };

#define MAX_TOLERANCES 64

typedef struct {
  char topic[CFS_LOG_NAME_LEN]; /* "" : the field in every topic */
  char field[CFS_LOG_NAME_LEN];
  double abs;
  int used; /* matched a field of some sample */
} tolerance;

typedef struct {
  tolerance t[MAX_TOLERANCES];
  int n;
} tolerance_set;

/* KEY=ABS with KEY topic.field or field. Returns 0, or -1 with err. */
static int tolerance_parse(tolerance_set *ts, const char *arg, char *err, size_t errlen) {
  const char *eq = strchr(arg, '=');
  if (!eq || eq == arg) {
    snprintf(err, errlen, "--tolerance '%s': expected topic.field=ABS or field=ABS", arg);
    return -1;
  }
  if (ts->n == MAX_TOLERANCES) {
    snprintf(err, errlen, "more than %d --tolerance options", MAX_TOLERANCES);
    return -1;
  }
  tolerance *t = &ts->t[ts->n];
  memset(t, 0, sizeof *t);
  size_t key_len = (size_t)(eq - arg);
  const char *dot = memchr(arg, '.', key_len);
  size_t topic_len = dot ? (size_t)(dot - arg) : 0;
  size_t field_len = dot ? key_len - topic_len - 1 : key_len;
  const char *field = dot ? dot + 1 : arg;
  if ((dot && topic_len == 0) || field_len == 0 || topic_len >= sizeof t->topic ||
      field_len >= sizeof t->field || memchr(field, '.', field_len)) {
    snprintf(err, errlen, "--tolerance '%s': the key must be topic.field or field", arg);
    return -1;
  }
  snprintf(t->topic, sizeof t->topic, "%.*s", (int)topic_len, arg);
  snprintf(t->field, sizeof t->field, "%.*s", (int)field_len, field);
  char *end = NULL;
  errno = 0;
  t->abs = strtod(eq + 1, &end);
  if (errno || end == eq + 1 || *end || !(t->abs >= 0) || isinf(t->abs)) {
    snprintf(err, errlen, "--tolerance '%s': ABS must be a finite number >= 0", arg);
    return -1;
  }
  for (int i = 0; i < ts->n; i++)
    if (strcmp(ts->t[i].topic, t->topic) == 0 && strcmp(ts->t[i].field, t->field) == 0) {
      snprintf(err, errlen, "--tolerance '%s': key given twice", arg);
      return -1;
    }
  ts->n++;
  return 0;
}

/* The tolerance for a field of a topic, or NULL (exact). */
static tolerance *tolerance_find(tolerance_set *ts, const char *topic, const char *field) {
  tolerance *any = NULL;
  for (int i = 0; i < ts->n; i++) {
    tolerance *t = &ts->t[i];
    if (strcmp(t->field, field) != 0) continue;
    if (strcmp(t->topic, topic) == 0) return t;
    if (!t->topic[0]) any = t;
  }
  return any;
}

/* Exact: the same bits (so 0 and -0 differ, a NaN equals the same NaN). */
static int values_match(double run, double golden, const tolerance *t) {
  if (!t) return memcmp(&run, &golden, sizeof run) == 0;
  if (isnan(run) || isnan(golden)) return isnan(run) && isnan(golden);
  return fabs(run - golden) <= t->abs;
}

/* A run directory means its run.cbor. */
static void log_path(const char *arg, char *out, size_t outlen) {
  struct stat st;
  if (stat(arg, &st) == 0 && S_ISDIR(st.st_mode))
    snprintf(out, outlen, "%s/run.cbor", arg);
  else
    snprintf(out, outlen, "%s", arg);
}

/* Order-independent FNV-1a digest of the resolved parameters, to name a parameter set. */
static uint64_t params_digest(const cfs_log_header *h) {
  uint64_t sum = 0;
  for (size_t i = 0; i < h->n_params; i++) {
    uint64_t x = 1469598103934665603ull;
    for (const char *s = h->params[i].key; *s; s++)
      x = (x ^ (unsigned char)*s) * 1099511628211ull;
    x = (x ^ '=') * 1099511628211ull;
    for (const char *s = h->params[i].value; *s; s++)
      x = (x ^ (unsigned char)*s) * 1099511628211ull;
    sum += x;
  }
  return sum;
}

static const char *param_value(const cfs_log_header *h, const char *key) {
  for (size_t i = 0; i < h->n_params; i++)
    if (strcmp(h->params[i].key, key) == 0) return h->params[i].value;
  return NULL;
}

/* The default of parameter key as the log header writes it (cfs_params_format of a defaulted
 * struct), into out. 0, or -1 when no table of this build knows the key. */
static int param_default_text(const char *key, char *out, size_t outlen) {
  size_t n_tables = 0;
  const cfs_param_table *const *tables = cfs_registry_tables(&n_tables);
  for (size_t i = 0; i < n_tables; i++) {
    const cfs_param_def *def = cfs_params_find(tables[i], key);
    if (!def) continue;
    void *params = calloc(1, tables[i]->struct_size);
    if (!params) return -1;
    cfs_params_default(tables[i], params);
    cfs_params_format(def, params, out, outlen);
    free(params);
    return 0;
  }
  return -1;
}

/* A parameter in one header only: equal when it holds its default (printed as a note), else a
 * difference. Returns 1 when it counts. */
static int one_sided_param(const char *side, const char *key, const char *value) {
  char def[CFS_PARAM_STRLEN + 32];
  if (param_default_text(key, def, sizeof def) == 0 && strcmp(def, value) == 0) {
    printf("note: parameter %s: only in %s, at its default (%s): equal\n", key, side, value);
    return 0;
  }
  printf("header: parameter %s: only in %s (%s)\n", key, side, value);
  return 1;
}

/* --ignore-param KEY: a parameter expected to differ (reported, not a mismatch). */
#define MAX_IGNORED 64
typedef struct {
  const char *key[MAX_IGNORED];
  int n;
} ignored_params;

static int is_ignored(const ignored_params *ig, const char *key) {
  for (int i = 0; i < ig->n; i++)
    if (strcmp(ig->key[i], key) == 0) return 1;
  return 0;
}

/* Prints every header difference; returns how many count (ignored parameters are printed as
 * notes). The run id always differs: not compared. */
static int compare_headers(const cfs_log_header *run, const cfs_log_header *gold,
                           const ignored_params *ig) {
  int n = 0;
  if (strcmp(run->scenario, gold->scenario) != 0)
    printf("header: scenario: run '%s', golden '%s'\n", run->scenario, gold->scenario), n++;
  if (run->seed != gold->seed)
    printf("header: seed: run %llu, golden %llu\n", (unsigned long long)run->seed,
           (unsigned long long)gold->seed),
        n++;
  if (run->base_rate_hz != gold->base_rate_hz)
    printf("header: base_rate_hz: run %u, golden %u\n", run->base_rate_hz, gold->base_rate_hz), n++;
  if (run->end_tick != gold->end_tick)
    printf("header: end_tick: run %lld, golden %lld\n", (long long)run->end_tick,
           (long long)gold->end_tick),
        n++;
  int params = 0;
  for (size_t i = 0; i < gold->n_params; i++) {
    const char *v = param_value(run, gold->params[i].key);
    if (!v)
      params += one_sided_param("golden", gold->params[i].key, gold->params[i].value);
    else if (strcmp(v, gold->params[i].value) != 0 && is_ignored(ig, gold->params[i].key))
      printf("note: parameter %s: run %s, golden %s (--ignore-param)\n", gold->params[i].key, v,
             gold->params[i].value);
    else if (strcmp(v, gold->params[i].value) != 0)
      printf("header: parameter %s: run %s, golden %s\n", gold->params[i].key, v,
             gold->params[i].value),
          params++;
  }
  for (size_t i = 0; i < run->n_params; i++)
    if (!param_value(gold, run->params[i].key))
      params += one_sided_param("run", run->params[i].key, run->params[i].value);
  if (params)
    printf("header: parameter digest: run %016llx, golden %016llx (%d parameter%s)\n",
           (unsigned long long)params_digest(run), (unsigned long long)params_digest(gold), params,
           params > 1 ? "s differ" : " differs");
  n += params;
  int same_parts = run->n_participants == gold->n_participants;
  for (size_t i = 0; same_parts && i < run->n_participants; i++)
    same_parts = strcmp(run->participants[i].name, gold->participants[i].name) == 0 &&
                 strcmp(run->participants[i].role, gold->participants[i].role) == 0;
  if (!same_parts) {
    printf("header: participants differ:\n  run:   ");
    for (size_t i = 0; i < run->n_participants; i++)
      printf(" %s(%s)", run->participants[i].name, run->participants[i].role);
    printf("\n  golden:");
    for (size_t i = 0; i < gold->n_participants; i++)
      printf(" %s(%s)", gold->participants[i].name, gold->participants[i].role);
    printf("\n");
    n++;
  }
  int same_topics = run->n_topics == gold->n_topics;
  for (size_t i = 0; same_topics && i < run->n_topics; i++)
    same_topics = strcmp(run->topics[i].topic, gold->topics[i].topic) == 0 &&
                  strcmp(run->topics[i].type, gold->topics[i].type) == 0 &&
                  run->topics[i].period_ticks == gold->topics[i].period_ticks;
  if (!same_topics) {
    printf("header: topics differ:\n  run:   ");
    for (size_t i = 0; i < run->n_topics; i++)
      printf(" %s(%s, %lld ticks)", run->topics[i].topic, run->topics[i].type,
             (long long)run->topics[i].period_ticks);
    printf("\n  golden:");
    for (size_t i = 0; i < gold->n_topics; i++)
      printf(" %s(%s, %lld ticks)", gold->topics[i].topic, gold->topics[i].type,
             (long long)gold->topics[i].period_ticks);
    printf("\n");
    n++;
  }
  return n;
}

static void print_where(const char *label, const cfs_log_sample *s) {
  printf("%s topic %s, vehicle %u, tick %lld, writer %s", label, s->topic, s->vehicle,
         (long long)s->tick, s->writer);
}

/* Fields of two samples with the same identity. Returns 1 if they match; else prints the
 * first differing field when `report` and returns 0. */
static int compare_fields(const cfs_log_sample *run, const cfs_log_sample *gold, tolerance_set *ts,
                          uint64_t index, int report) {
  for (int f = 0; f < gold->n_fields; f++) {
    const cfs_log_field *g = &gold->fields[f];
    const cfs_log_field *r = cfs_log_sample_field(run, g->name);
    if (!r || r->count != g->count) {
      if (report) {
        printf("first divergence at sample %llu:", (unsigned long long)index);
        print_where("", gold);
        if (!r)
          printf(", field %s: missing in run\n", g->name);
        else
          printf(", field %s: run has %d values, golden %d\n", g->name, r->count, g->count);
      }
      return 0;
    }
    const tolerance *t = tolerance_find(ts, gold->topic, g->name);
    for (int k = 0; k < g->count; k++) {
      if (values_match(r->v[k], g->v[k], t)) continue;
      if (report) {
        printf("first divergence at sample %llu:", (unsigned long long)index);
        print_where("", gold);
        printf(", field %s[%d]: run %.17g, golden %.17g (difference %.3g, ", g->name, k, r->v[k],
               g->v[k], r->v[k] - g->v[k]);
        if (t)
          printf("tolerance %s%s%s=%.17g)\n", t->topic, t->topic[0] ? "." : "", t->field, t->abs);
        else
          printf("exact)\n");
      }
      return 0;
    }
  }
  for (int f = 0; f < run->n_fields; f++)
    if (!cfs_log_sample_field(gold, run->fields[f].name)) {
      if (report) {
        printf("first divergence at sample %llu:", (unsigned long long)index);
        print_where("", gold);
        printf(", field %s: missing in golden\n", run->fields[f].name);
      }
      return 0;
    }
  return 1;
}

static int same_identity(const cfs_log_sample *a, const cfs_log_sample *b) {
  return strcmp(a->topic, b->topic) == 0 && a->vehicle == b->vehicle && a->tick == b->tick &&
         strcmp(a->writer, b->writer) == 0;
}

static void usage(FILE *out) {
  fprintf(out,
          "usage: %s RUN --against GOLDEN [--tolerance KEY=ABS]... [--ignore-param KEY]...\n"
          "  RUN, GOLDEN   run directories (their run.cbor) or .cbor log files\n"
          "  --tolerance   accept |run - golden| <= ABS for the values of KEY, where KEY is\n"
          "                topic.field (state.pos_m) or field (rpy_deg, in every topic);\n"
          "                topic.field wins over field; everything else must be identical\n"
          "  --ignore-param KEY  a difference in parameter KEY is noted, not a mismatch\n"
          "  exit status: 0 match, 1 the logs differ, 2 usage error or unreadable log\n",
          cfs_version_command(ME));
}

typedef struct {
  char path[1024];
  cfs_log_header h;
  cfs_log_reader *r;
} log_in;

/* Next sample: 1, 0 at the clean end, or -1 with the reason printed (unreadable). */
static int next_sample(log_in *in, cfs_log_sample *s) {
  char err[512];
  int rc = cfs_log_reader_next(in->r, s, err, sizeof err);
  if (rc < 0) fprintf(stderr, ME ": %s\n", err);
  return rc;
}

int main(int argc, char **argv) {
  /* -h, --help and --version, the same in every cfsim program */
  int standard = cfs_version_standard_options(argc, argv, "cfsim-check", usage);
  if (standard >= 0) return standard;
  const char *run_arg = NULL, *gold_arg = NULL;
  static tolerance_set ts;
  static ignored_params ig;
  char err[512];
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--against") == 0 && i + 1 < argc) {
      gold_arg = argv[++i];
    } else if (strcmp(argv[i], "--tolerance") == 0 && i + 1 < argc) {
      if (tolerance_parse(&ts, argv[++i], err, sizeof err) != 0) {
        fprintf(stderr, ME ": %s\n", err);
        return CHECK_BAD_INPUT;
      }
    } else if (strcmp(argv[i], "--ignore-param") == 0 && i + 1 < argc) {
      if (ig.n == MAX_IGNORED) {
        fprintf(stderr, ME ": more than %d --ignore-param options\n", MAX_IGNORED);
        return CHECK_BAD_INPUT;
      }
      ig.key[ig.n++] = argv[++i];
    } else if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
      usage(stdout);
      return CHECK_MATCH;
    } else if (argv[i][0] != '-' && !run_arg) {
      run_arg = argv[i];
    } else {
      usage(stderr);
      return CHECK_BAD_INPUT;
    }
  }
  if (!run_arg || !gold_arg) {
    usage(stderr);
    return CHECK_BAD_INPUT;
  }
  log_in run = {0}, gold = {0};
  log_path(run_arg, run.path, sizeof run.path);
  log_path(gold_arg, gold.path, sizeof gold.path);
  run.r = cfs_log_reader_open(run.path, &run.h, err, sizeof err);
  if (!run.r) {
    fprintf(stderr, ME ": run log: %s\n", err);
    return CHECK_BAD_INPUT;
  }
  gold.r = cfs_log_reader_open(gold.path, &gold.h, err, sizeof err);
  if (!gold.r) {
    fprintf(stderr, ME ": golden log: %s\n", err);
    cfs_log_reader_close(run.r);
    return CHECK_BAD_INPUT;
  }
  int status = CHECK_MATCH;
  int header_diffs = compare_headers(&run.h, &gold.h, &ig);
  if (header_diffs) status = CHECK_MISMATCH;

  /* samples in order: the first difference is reported in full, later ones are counted while
   * the two streams stay aligned (same topic, vehicle, tick and writer at each position) */
  static cfs_log_sample rs, gs;
  uint64_t index = 0, differing = 0;
  int aligned = 1, rr, gr;
  for (;;) {
    rr = next_sample(&run, &rs);
    gr = next_sample(&gold, &gs);
    if (rr < 0 || gr < 0) {
      status = CHECK_BAD_INPUT;
      break;
    }
    if (rr == 0 || gr == 0) {
      if (rr != gr) {
        const cfs_log_sample *extra = rr ? &rs : &gs;
        if (differing == 0) {
          printf("first divergence at sample %llu: the %s log ends; the %s log goes on with",
                 (unsigned long long)index, rr ? "golden" : "run", rr ? "run" : "golden");
          print_where("", extra);
          printf("\n");
        }
        differing++;
        aligned = 0;
        status = CHECK_MISMATCH;
      }
      break;
    }
    if (!same_identity(&rs, &gs)) {
      if (differing == 0) {
        printf("first divergence at sample %llu: the logs hold different samples here:\n",
               (unsigned long long)index);
        print_where("  run:   ", &rs);
        printf("\n");
        print_where("  golden:", &gs);
        printf("\n");
      }
      differing++;
      aligned = 0;
      status = CHECK_MISMATCH;
      break;
    }
    for (int f = 0; f < gs.n_fields; f++) {
      tolerance *t = tolerance_find(&ts, gs.topic, gs.fields[f].name);
      if (t) t->used = 1;
    }
    if (!compare_fields(&rs, &gs, &ts, index, differing == 0)) {
      differing++;
      status = CHECK_MISMATCH;
    }
    index++;
  }
  if (status != CHECK_BAD_INPUT) {
    const cfs_log_trailer *rt = cfs_log_reader_trailer(run.r), *gt = cfs_log_reader_trailer(gold.r);
    if (rt && gt && strcmp(rt->exit, gt->exit) != 0)
      printf("trailer: exit: run '%s', golden '%s'\n", rt->exit, gt->exit), status = CHECK_MISMATCH;
    if (rt && gt && rt->last_complete_tick != gt->last_complete_tick)
      printf("trailer: last_complete_tick: run %lld, golden %lld\n",
             (long long)rt->last_complete_tick, (long long)gt->last_complete_tick),
          status = CHECK_MISMATCH;
    /* a tolerance that matched nothing is a typo: it would silently check nothing */
    for (int i = 0; i < ts.n && aligned; i++)
      if (!ts.t[i].used) {
        fprintf(stderr, ME ": --tolerance %s%s%s matches no field of any sample\n", ts.t[i].topic,
                ts.t[i].topic[0] ? "." : "", ts.t[i].field);
        status = CHECK_BAD_INPUT;
      }
  }
  if (status == CHECK_MATCH)
    printf(ME ": match: %llu samples, %s against %s\n", (unsigned long long)index, run.path,
           gold.path);
  else if (status == CHECK_MISMATCH)
    printf(ME ": MISMATCH: %d header difference%s, %llu differing sample%s%s (%s against %s)\n",
           header_diffs, header_diffs == 1 ? "" : "s", (unsigned long long)differing,
           differing == 1 ? "" : "s", aligned ? "" : " before the logs lost alignment", run.path,
           gold.path);
  cfs_log_reader_close(run.r);
  cfs_log_reader_close(gold.r);
  return status;
}
