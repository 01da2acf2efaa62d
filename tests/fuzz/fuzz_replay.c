/* Replay: runs a fuzz harness (LLVMFuzzerTestOneInput) once on every file given, or on every
 * file of every directory given, so seed corpora and past crash inputs are re-checked by the
 * normal (gcc, optionally sanitized) build without libFuzzer. Files whose names start with '.'
 * are skipped. Fails if an argument cannot be read or no input was found at all. */
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Reads path into a buffer of exactly its size, so a read past the end is an ASan report. */
static int replay_file(const char *path) {
  FILE *f = fopen(path, "rb");
  if (f == NULL) {
    fprintf(stderr, "replay: %s: cannot open\n", path);
    return -1;
  }
  struct stat st;
  if (fstat(fileno(f), &st) != 0) {
    fprintf(stderr, "replay: %s: cannot stat\n", path);
    fclose(f);
    return -1;
  }
  size_t size = (size_t)st.st_size;
  uint8_t *data = malloc(size > 0 ? size : 1);
  if (data == NULL || fread(data, 1, size, f) != size) {
    fprintf(stderr, "replay: %s: cannot read %zu bytes\n", path, size);
    free(data);
    fclose(f);
    return -1;
  }
  fclose(f);
  LLVMFuzzerTestOneInput(data, size);
  free(data);
  return 0;
}

static int replay_dir(const char *dir, size_t *n_inputs) {
  DIR *d = opendir(dir);
  if (d == NULL) {
    fprintf(stderr, "replay: %s: cannot open directory\n", dir);
    return -1;
  }
  int rc = 0;
  struct dirent *e;
  while (rc == 0 && (e = readdir(d)) != NULL) {
    if (e->d_name[0] == '.') continue;
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    rc = replay_file(path);
    if (rc == 0) ++*n_inputs;
  }
  closedir(d);
  return rc;
}

int main(int argc, char **argv) {
  size_t n_inputs = 0;
  for (int i = 1; i < argc; i++) {
    struct stat st;
    if (stat(argv[i], &st) != 0) {
      fprintf(stderr, "replay: %s: no such file or directory\n", argv[i]);
      return 1;
    }
    int rc = S_ISDIR(st.st_mode) ? replay_dir(argv[i], &n_inputs) : replay_file(argv[i]);
    if (rc != 0) return 1;
    if (!S_ISDIR(st.st_mode)) n_inputs++;
  }
  if (n_inputs == 0) {
    fprintf(stderr, "replay: no inputs found\n");
    return 1;
  }
  printf("replay: %zu inputs, no failure\n", n_inputs);
  return 0;
}
