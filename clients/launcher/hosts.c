/* hosts: a multi-host run (hosts.h). */
#include "hosts.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "rundir.h"
#include "supervise.h"

/* Names go into file names and XML attributes; addresses into XML and shell commands. */
static int plain_word(const char *s, const char *extra) {
  if (!*s) return 0;
  for (; *s; s++)
    if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') ||
          strchr(extra, *s)))
      return 0;
  return 1;
}

static int host_assign(int *slot, int host, const host_plan *hp, const char *who, char *err,
                       size_t errlen) {
  if (*slot >= 0 && *slot != host) {
    snprintf(err, errlen, "'%s' is on two hosts (%s and %s)", who, hp->h[*slot].name,
             hp->h[host].name);
    return -1;
  }
  *slot = host;
  return 0;
}
int hosts_load(const char *file, const cfs_lineup *lineup, host_plan *hp, char *err,
               size_t errlen) {
  FILE *f = fopen(file, "r");
  if (!f) {
    snprintf(err, errlen, "cannot read hosts file %s: %s", file, strerror(errno));
    return -1;
  }
  memset(hp, 0, sizeof *hp);
  hp->master = -1;
  for (int i = 0; i < lineup->n; i++)
    hp->of[i] = -1;
  char line[1024], e2[512];
  int lineno = 0, rc = 0;
  while (rc == 0 && fgets(line, sizeof line, f)) {
    lineno++;
    char *hash = strchr(line, '#');
    if (hash) *hash = '\0';
    char *save = NULL, *name = strtok_r(line, " \t\r\n", &save);
    if (!name) continue;
    char *address = strtok_r(NULL, " \t\r\n", &save);
    char *members = strtok_r(NULL, " \t\r\n", &save);
    char *iface = strtok_r(NULL, " \t\r\n", &save);
    if (!members || strtok_r(NULL, " \t\r\n", &save)) {
      snprintf(e2, sizeof e2, "expected: name address participant[,participant...] [interface]");
      rc = -1;
    } else if (hp->n == MAX_HOSTS) {
      snprintf(e2, sizeof e2, "more than %d hosts", MAX_HOSTS);
      rc = -1;
    } else if (!plain_word(name, "_.-") || !plain_word(address, "_.:-") ||
               (iface && !plain_word(iface, "_.:-"))) {
      snprintf(e2, sizeof e2,
               "host name, address and interface may hold only letters, digits "
               "and _ . : -");
      rc = -1;
    }
    for (int k = 0; rc == 0 && k < hp->n; k++)
      if (strcmp(hp->h[k].name, name) == 0) {
        snprintf(e2, sizeof e2, "host '%s' is listed twice", name);
        rc = -1;
      }
    if (rc) break;
    int host = hp->n++;
    run_host *h = &hp->h[host];
    snprintf(h->name, sizeof h->name, "%s", name);
    snprintf(h->address, sizeof h->address, "%s", address);
    snprintf(h->interface, sizeof h->interface, "%s", iface ? iface : "");
    char *msave = NULL;
    for (char *who = strtok_r(members, ",", &msave); who && rc == 0;
         who = strtok_r(NULL, ",", &msave)) {
      int found = 0;
      if (strcmp(who, "timemaster") == 0) {
        found = 1;
        rc = host_assign(&hp->master, host, hp, who, e2, sizeof e2);
      }
      /* a participant's name; else every participant of that role */
      for (int i = 0; i < lineup->n && !found; i++)
        if (strcmp(lineup->e[i].name, who) == 0) {
          found = 1;
          rc = host_assign(&hp->of[i], host, hp, who, e2, sizeof e2);
        }
      int by_name = found;
      for (int i = 0; i < lineup->n && !by_name && rc == 0; i++)
        if (strcmp(lineup->e[i].role, who) == 0) {
          found = 1;
          rc = host_assign(&hp->of[i], host, hp, lineup->e[i].name, e2, sizeof e2);
        }
      if (rc == 0 && !found) {
        snprintf(e2, sizeof e2,
                 "'%s' is neither the timemaster nor a participant or role of "
                 "this scenario",
                 who);
        rc = -1;
      }
    }
  }
  fclose(f);
  if (rc) {
    snprintf(err, errlen, "hosts file %s line %d: %s", file, lineno, e2);
    return -1;
  }
  char missing[512] = "";
  size_t used = 0;
  if (hp->master < 0) used += (size_t)snprintf(missing, sizeof missing, "timemaster");
  for (int i = 0; i < lineup->n && used < sizeof missing; i++)
    if (hp->of[i] < 0)
      used += (size_t)snprintf(missing + used, sizeof missing - used, "%s%s", used ? ", " : "",
                               lineup->e[i].name);
  if (used) {
    snprintf(err, errlen, "hosts file %s places no host for: %s", file, missing);
    return -1;
  }
  return 0;
}

/* DIR/cyclonedds-NAME.xml for every host: its interface, every host a unicast peer. */
int hosts_write_configs(host_plan *hp, const char *datadir, const char *dir, const char *tag,
                        const char *whc, char *err, size_t errlen) {
  char peers[MAX_HOSTS * 160];
  size_t used = 0;
  for (int k = 0; k < hp->n; k++)
    used += (size_t)snprintf(peers + used, sizeof peers - used, "%s<Peer address=\"%s\"/>",
                             k ? "\n" : "", hp->h[k].address);
  for (int k = 0; k < hp->n; k++) {
    run_host *h = &hp->h[k];
    char iface[160];
    if (!h->interface[0])
      snprintf(iface, sizeof iface, "address=\"%s\"", h->address);
    else if (strcmp(h->interface, "auto") == 0)
      snprintf(iface, sizeof iface, "autodetermine=\"true\"");
    else
      snprintf(iface, sizeof iface, "name=\"%s\"", h->interface);
    snprintf(h->config, sizeof h->config, "%s/cyclonedds-%s.xml", dir, h->name);
    const tpl_subst lan[] = {
        {"@TAG@", tag}, {"@INTERFACE@", iface}, {"@PEERS@", peers}, {"@WHC_HIGH_INIT@", whc}};
    if (rundir_write_config(datadir, "lan.xml.in", h->config, lan, 4, err, errlen) != 0) return -1;
  }
  return 0;
}

/* Append text to a shell command as it is (operators). */
static void shell_raw(char *out, size_t outlen, const char *text) {
  size_t used = strlen(out);
  if (used < outlen) snprintf(out + used, outlen - used, "%s", text);
}

void shell_word(char *out, size_t outlen, const char *s) {
  if (plain_word(s, "_./:=,@%+-")) {
    shell_raw(out, outlen, s);
    return;
  }
  shell_raw(out, outlen, "'");
  for (char one[2] = {0, 0}; *s; s++) {
    one[0] = *s;
    shell_raw(out, outlen, *s == '\'' ? "'\\''" : one);
  }
  shell_raw(out, outlen, "'");
}

int host_command(char *out, size_t outlen, const char *dir, const run_host *h, char *const argv[]) {
  char uri[760];
  snprintf(uri, sizeof uri, "file://%s", h->config);
  out[0] = '\0';
  shell_raw(out, outlen, "cd ");
  shell_word(out, outlen, dir);
  shell_raw(out, outlen, " && CYCLONEDDS_URI=");
  shell_word(out, outlen, uri);
  shell_raw(out, outlen, " exec");
  for (int i = 0; argv[i]; i++) {
    shell_raw(out, outlen, " ");
    shell_word(out, outlen, argv[i]);
  }
  return strlen(out) + 1 < outlen ? 0 : -1;
}

pid_t start_process(process_start *ps, int host, const char *name, char *const argv[],
                    const char *dds_uri, int keep_fd) {
  /* a local participant's stderr comes through the launcher: its last line names a failure */
  if (!ps->hp) return sup_spawn(name, argv, dds_uri, keep_fd < 0, keep_fd);
  char cmd[sizeof ps->cmd[0]];
  if (host_command(cmd, sizeof cmd, ps->dir, &ps->hp->h[host], argv) != 0) {
    errno = ENAMETOOLONG;
    return -1;
  }
  if (ps->print_only) {
    int k = ps->n_cmds++;
    ps->cmd_host[k] = host;
    snprintf(ps->cmd_name[k], sizeof ps->cmd_name[k], "%s", name);
    memcpy(ps->cmd[k], cmd, sizeof cmd);
    return 0;
  }
  /* UNTESTED (no ssh hosts here): -tt gives the remote process a terminal, so it gets SIGHUP
   * when this ssh goes away (Ctrl-C or a kill here stops the remote side too) */
  char *ssh[] = {"ssh", "-n", "-tt", "-o", "BatchMode=yes", (char *)ps->hp->h[host].address,
                 cmd,   NULL};
  return sup_spawn(name, ssh, NULL, 0, -1);
}

void print_host_commands(const process_start *ps, const char *scenario_name,
                         double start_timeout_s) {
  printf("# cfsim: multi-host run of '%s', run directory %s\n"
         "# Copy the run directory to the same path on every host (it holds the resolved scenario\n"
         "# and one Cyclone configuration per host; the programs must be at the same paths too),\n"
         "# then run each command in its own shell on its host, all within %.0f s\n"
         "# (run.start_timeout_s). The time-master writes summary.json, the recorder run.cbor.\n",
         scenario_name, ps->dir, start_timeout_s);
  for (int k = 0; k < ps->hp->n; k++) {
    printf("# host %s %s:", ps->hp->h[k].name, ps->hp->h[k].address);
    for (int i = 0; i < ps->n_cmds; i++)
      if (ps->cmd_host[i] == k) printf(" %s", ps->cmd_name[i]);
    printf("\n");
    for (int i = 0; i < ps->n_cmds; i++)
      if (ps->cmd_host[i] == k) printf("%s\n", ps->cmd[i]);
  }
}

/* UNTESTED (no ssh hosts here). */
int copy_run_dir(const host_plan *hp, const char *dir, const char *scn, char *err, size_t errlen) {
  for (int k = 0; k < hp->n; k++) {
    const run_host *h = &hp->h[k];
    char target[700], mkdir_cmd[800] = "mkdir -p ";
    snprintf(target, sizeof target, "%s:%s/", h->address, dir);
    shell_word(mkdir_cmd, sizeof mkdir_cmd, dir);
    char *mk[] = {"ssh", "-n", "-o", "BatchMode=yes", (char *)h->address, mkdir_cmd, NULL};
    char *cp[] = {"scp", "-q", "-o", "BatchMode=yes", (char *)scn, (char *)h->config, target, NULL};
    if (sup_run_to_end(mk) != 0 || sup_run_to_end(cp) != 0) {
      snprintf(err, errlen, "cannot copy the run directory to host %s (%s) over ssh", h->name,
               h->address);
      return -1;
    }
  }
  return 0;
}
