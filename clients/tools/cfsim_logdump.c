/* cfsim-logdump: a run log as text, one sample per line
 *   topic vehicle tick writer field=v[,v...] ...
 * with values in %.17g, so two dumps compare exactly. A cut-short or corrupt log prints its
 * valid prefix, then the reason on stderr, and exits 1. */
#include <stdio.h>

#include "cfs_log.h"
#include "cfs_version.h"

static void usage(FILE *out) {
  fprintf(out, "usage: cfsim-logdump RUN.cbor\n"
               "  Prints a run log as text, one sample per line (values in %%.17g).\n");
}

int main(int argc, char **argv) {
  int standard = cfs_version_standard_options(argc, argv, "cfsim-logdump", usage);
  if (standard >= 0) return standard;
  if (argc != 2) {
    usage(stderr);
    return 2;
  }
  char err[512];
  cfs_log_header h;
  cfs_log_reader *r = cfs_log_reader_open(argv[1], &h, err, sizeof err);
  if (!r) {
    fprintf(stderr, "cfsim-logdump: %s\n", err);
    return 1;
  }
  cfs_log_sample s;
  int rc;
  uint32_t episode = 0;
  while ((rc = cfs_log_reader_next(r, &s, err, sizeof err)) == 1) {
    if (s.episode != episode) { /* an episode item came before this sample */
      const cfs_log_episode *e = cfs_log_reader_episode(r);
      printf("# episode %u seed %llu after tick %lld", e->episode, (unsigned long long)e->seed,
             (long long)e->after_tick);
      for (int i = 0; i < e->n_settings; i++)
        printf(" %s", e->settings[i]);
      printf("\n");
      episode = s.episode;
    }
    printf("%s %u %lld %s", s.topic, s.vehicle, (long long)s.tick, s.writer);
    for (int f = 0; f < s.n_fields; f++) {
      printf(" %s=", s.fields[f].name);
      for (int k = 0; k < s.fields[f].count; k++)
        printf("%s%.17g", k ? "," : "", s.fields[f].v[k]);
    }
    printf("\n");
  }
  if (rc < 0)
    fprintf(stderr, "cfsim-logdump: %s\n", err);
  else {
    const cfs_log_trailer *t = cfs_log_reader_trailer(r);
    fprintf(stderr, "cfsim-logdump: %llu samples, exit: %s, last complete tick %lld\n",
            (unsigned long long)cfs_log_reader_samples(r), t->exit,
            (long long)t->last_complete_tick);
  }
  cfs_log_reader_close(r);
  return rc < 0 ? 1 : 0;
}
