/* cfsim-export: `./cfsim export RUN --csv FILE`. RUN is a run directory or its run.cbor. */
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "cfs_export.h"

int main(int argc, char **argv) {
  const char *run = NULL, *csv = NULL;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--csv") == 0 && i + 1 < argc)
      csv = argv[++i];
    else if (!run && argv[i][0] != '-')
      run = argv[i];
    else {
      run = NULL;
      break;
    }
  }
  if (!run || !csv) {
    fprintf(stderr, "usage: ./cfsim export RUN --csv FILE   (RUN: a run directory or run.cbor)\n");
    return 2;
  }
  char path[1024];
  struct stat st;
  if (stat(run, &st) == 0 && S_ISDIR(st.st_mode))
    snprintf(path, sizeof path, "%s/run.cbor", run);
  else
    snprintf(path, sizeof path, "%s", run);
  char err[1024] = "";
  int rc = cfs_export_paper_csv(path, csv, err, sizeof err);
  if (rc < 0) {
    fprintf(stderr, "cfsim export: %s\n", err);
    return 1;
  }
  if (rc > 0 || err[0]) {
    fprintf(stderr, "cfsim export: warning: %s\n", err);
    return 1;
  }
  return 0;
}
