/* The launcher's hosts part: a remote command is quoted so the remote shell gives every program
 * exactly its argument, whatever the argument holds; a hosts file places every process once
 * and names the line of a mistake. */
#define _GNU_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "hosts.h"

static void quoted(const char *word, char *out, size_t outlen) {
  out[0] = '\0';
  shell_word(out, outlen, word);
}

static void plain_words_stay_as_they_are(void **state) {
  (void)state;
  char out[256];
  quoted("/tmp/run-1/scenario.yaml", out, sizeof out);
  assert_string_equal(out, "/tmp/run-1/scenario.yaml");
  quoted("file:///a/cyclonedds-h1.xml", out, sizeof out);
  assert_string_equal(out, "file:///a/cyclonedds-h1.xml");
  quoted("--set=run.seed=7,x@y%z+", out, sizeof out);
  assert_string_equal(out, "--set=run.seed=7,x@y%z+");
}

static void other_words_are_single_quoted(void **state) {
  (void)state;
  char out[256];
  quoted("my run", out, sizeof out);
  assert_string_equal(out, "'my run'");
  quoted("it's", out, sizeof out);
  assert_string_equal(out, "'it'\\''s'");
  quoted("$(rm -rf ~)", out, sizeof out);
  assert_string_equal(out, "'$(rm -rf ~)'");
  quoted("", out, sizeof out); /* an empty argument stays an argument */
  assert_string_equal(out, "''");
}

/* What a POSIX shell makes of a quoted word: the word itself. */
static void shell_reads_back(const char *word) {
  char cmd[2048] = "printf %s ";
  shell_word(cmd, sizeof cmd, word);
  FILE *p = popen(cmd, "r");
  assert_non_null(p);
  char got[1024] = "";
  size_t n = fread(got, 1, sizeof got - 1, p);
  got[n] = '\0';
  assert_int_equal(pclose(p), 0);
  assert_string_equal(got, word);
}

static void a_shell_reads_every_word_back(void **state) {
  (void)state;
  const char *words[] = {"plain",     "two words", "it's",        "''",      "'\\''",
                         "a\"b",      "$HOME",     "`id`",        "a;b&c|d", "*?[x]",
                         "tab\there", "new\nline", "back\\slash", "~user",   "#not a comment",
                         "!bang",     "{a,b}",     "a>b<c",       "-n",      "x=1 y=2"};
  for (size_t i = 0; i < sizeof words / sizeof words[0]; i++)
    shell_reads_back(words[i]);
}

static void host_command_starts_the_program_there(void **state) {
  (void)state;
  run_host h = {.name = "h1", .address = "10.0.0.2", .config = "/runs/my run/cyclonedds-h1.xml"};
  char *argv[] = {"/opt/cfsim/bin/cfsim-physics",
                  "--scenario",
                  "/runs/my run/scenario.yaml",
                  "--name",
                  "physics",
                  NULL};
  char cmd[1024];
  assert_int_equal(host_command(cmd, sizeof cmd, "/runs/my run", &h, argv), 0);
  assert_string_equal(cmd, "cd '/runs/my run' && CYCLONEDDS_URI='file:///runs/my "
                           "run/cyclonedds-h1.xml' exec /opt/cfsim/bin/cfsim-physics --scenario "
                           "'/runs/my run/scenario.yaml' --name physics");
  /* a command that does not fit is refused, never cut */
  char small[40];
  assert_int_equal(host_command(small, sizeof small, "/runs/my run", &h, argv), -1);
}

static cfs_lineup two_participants(void) {
  cfs_lineup l = {.n = 2};
  snprintf(l.e[0].name, sizeof l.e[0].name, "physics");
  snprintf(l.e[0].role, sizeof l.e[0].role, "physics");
  snprintf(l.e[1].name, sizeof l.e[1].name, "rec");
  snprintf(l.e[1].role, sizeof l.e[1].role, "recorder");
  return l;
}

/* hosts_load on a file holding text; its message in err. */
static int load(const char *text, host_plan *hp, char *err, size_t errlen) {
  char path[] = "/tmp/cfsim-test-hosts-XXXXXX";
  int fd = mkstemp(path);
  assert_true(fd >= 0);
  assert_int_equal(write(fd, text, strlen(text)), (ssize_t)strlen(text));
  close(fd);
  cfs_lineup l = two_participants();
  int rc = hosts_load(path, &l, hp, err, errlen);
  unlink(path);
  return rc;
}

static void hosts_file_places_every_process(void **state) {
  (void)state;
  host_plan hp;
  char err[512] = "";
  assert_int_equal(load("# two hosts\n"
                        "a 10.0.0.1 timemaster,recorder\n"
                        "b 10.0.0.2 physics eth1  # the other one\n",
                        &hp, err, sizeof err),
                   0);
  assert_int_equal(hp.n, 2);
  assert_int_equal(hp.master, 0);
  assert_int_equal(hp.of[0], 1); /* physics, by name */
  assert_int_equal(hp.of[1], 0); /* rec, by role */
  assert_string_equal(hp.h[1].interface, "eth1");
}

static void hosts_file_mistakes_are_named(void **state) {
  (void)state;
  host_plan hp;
  char err[512];
  assert_int_equal(
      load("a 10.0.0.1 timemaster,rec\nb 10.0.0.2 physics,rec\n", &hp, err, sizeof err), -1);
  assert_non_null(strstr(err, "line 2: 'rec' is on two hosts (a and b)"));
  assert_int_equal(load("a 10.0.0.1 timemaster,rec,nobody\n", &hp, err, sizeof err), -1);
  assert_non_null(strstr(err, "line 1: 'nobody' is neither"));
  assert_int_equal(load("a 10.0.0.1;reboot timemaster,rec,physics\n", &hp, err, sizeof err), -1);
  assert_non_null(strstr(err, "line 1: host name, address and interface may hold only"));
  assert_int_equal(load("a 10.0.0.1 timemaster,rec\n", &hp, err, sizeof err), -1);
  assert_non_null(strstr(err, "places no host for: physics"));
  assert_int_equal(load("a 10.0.0.1\n", &hp, err, sizeof err), -1);
  assert_non_null(strstr(err, "line 1: expected: name address participant"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(plain_words_stay_as_they_are),
      cmocka_unit_test(other_words_are_single_quoted),
      cmocka_unit_test(a_shell_reads_every_word_back),
      cmocka_unit_test(host_command_starts_the_program_there),
      cmocka_unit_test(hosts_file_places_every_process),
      cmocka_unit_test(hosts_file_mistakes_are_named),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
