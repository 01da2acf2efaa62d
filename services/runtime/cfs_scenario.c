/* cfs_scenario: YAML scenarios via libyaml, flattened to dotted keys. */
#include "cfs_scenario.h"

#include <ctype.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <yaml.h>

#include "cfs_build.h"

#define MAX_DEPTH 8

const char *cfs_scenario_dir(void) {
  const char *env = getenv("CFSIM_SCENARIO_DIR");
  return env && *env ? env : CFS_SOURCE_DIR "/services/scenarios";
}

static int find_entry(const cfs_scenario *sc, const char *key) {
  for (size_t i = 0; i < sc->n_entries; i++)
    if (strcmp(sc->entries[i].key, key) == 0) return (int)i;
  return -1;
}

static int put_entry(cfs_scenario *sc, const char *key, const char *value, const char *where,
                     char *err, size_t errlen) {
  if (strlen(key) >= CFS_SCN_KEYLEN || strlen(value) >= CFS_SCN_VALLEN) {
    snprintf(err, errlen, "%s: key or value of '%s' too long", where, key);
    return -1;
  }
  int i = find_entry(sc, key);
  if (i < 0) {
    if (sc->n_entries == sc->cap_entries) {
      size_t cap = sc->cap_entries ? 2 * sc->cap_entries : 32;
      cfs_scn_entry *e = realloc(sc->entries, cap * sizeof *e);
      if (!e) {
        snprintf(err, errlen, "out of memory");
        return -1;
      }
      sc->entries = e;
      sc->cap_entries = cap;
    }
    i = (int)sc->n_entries++;
  }
  cfs_scn_entry *e = &sc->entries[i];
  snprintf(e->key, sizeof e->key, "%s", key);
  snprintf(e->value, sizeof e->value, "%s", value);
  snprintf(e->where, sizeof e->where, "%s", where);
  return 0;
}

static int valid_key(const char *k) {
  if (!*k) return 0;
  for (const char *c = k; *c; c++)
    if (!(isalnum((unsigned char)*c) || *c == '_' || *c == '.')) return 0;
  return k[0] != '.' && k[strlen(k) - 1] != '.' && !strstr(k, "..");
}

void cfs_scenario_free(cfs_scenario *sc) {
  free(sc->entries);
  memset(sc, 0, sizeof *sc);
}

/* A key already seen in this file, as its dotted path, and the line it was on. */
typedef struct {
  char path[CFS_SCN_KEYLEN];
  unsigned long line;
} seen_key;

typedef struct {
  char key[MAX_DEPTH + 1][CFS_SCN_KEYLEN]; /* key[d]: current key of the mapping at depth d */
  int depth;                               /* number of open mappings */
  int expect_key[MAX_DEPTH + 1];
  int in_clients; /* inside the clients sequence */
  seen_key *seen; /* every key of the file so far: YAML forbids duplicates, libyaml allows them */
  size_t n_seen, cap_seen;
} parse_ctx;

static void join_key(const parse_ctx *p, const char *leaf, char *out, size_t outlen) {
  size_t used = 0;
  out[0] = '\0';
  for (int i = 1; i < p->depth; i++)
    used += (size_t)snprintf(out + used, outlen - used, "%s.", p->key[i]);
  snprintf(out + used, outlen - used, "%s", leaf);
}

/* Remembers the key at path (line is 1-based); a key seen before is refused naming both lines,
 * as "last one wins" would silently drop a value the user wrote. */
static int note_key(parse_ctx *p, const char *path, unsigned long line, const char *origin,
                    char *err, size_t errlen) {
  for (size_t i = 0; i < p->n_seen; i++)
    if (strcmp(p->seen[i].path, path) == 0) {
      snprintf(err, errlen, "%s:%lu: duplicate key '%s' (first at %s:%lu)", origin, line, path,
               origin, p->seen[i].line);
      return -1;
    }
  if (p->n_seen == p->cap_seen) {
    size_t cap = p->cap_seen ? 2 * p->cap_seen : 64;
    seen_key *k = realloc(p->seen, cap * sizeof *k);
    if (!k) {
      snprintf(err, errlen, "out of memory");
      return -1;
    }
    p->seen = k;
    p->cap_seen = cap;
  }
  snprintf(p->seen[p->n_seen].path, CFS_SCN_KEYLEN, "%s", path);
  p->seen[p->n_seen++].line = line;
  return 0;
}

int cfs_scenario_parse(cfs_scenario *sc, const char *text, size_t len, const char *origin,
                       char *err, size_t errlen) {
  yaml_parser_t parser;
  if (!yaml_parser_initialize(&parser)) {
    snprintf(err, errlen, "%s: cannot initialise the YAML parser", origin);
    return -1;
  }
  yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
  parse_ctx p;
  memset(&p, 0, sizeof p);
  int rc = 0, done = 0, docs = 0;
  char where[600];
  while (!done && rc == 0) {
    yaml_event_t ev;
    if (!yaml_parser_parse(&parser, &ev)) {
      snprintf(err, errlen, "%s:%lu: %s", origin, (unsigned long)parser.problem_mark.line + 1,
               parser.problem ? parser.problem : "YAML syntax error");
      rc = -1;
      break;
    }
    snprintf(where, sizeof where, "%s:%lu", origin, (unsigned long)ev.start_mark.line + 1);
    switch (ev.type) {
    case YAML_STREAM_END_EVENT:
      done = 1;
      break;
    case YAML_DOCUMENT_START_EVENT:
      if (++docs > 1) {
        snprintf(err, errlen, "%s: only one YAML document is allowed", where);
        rc = -1;
      }
      break;
    case YAML_MAPPING_START_EVENT:
      if (p.in_clients) {
        snprintf(err, errlen, "%s: clients must be a list of names", where);
        rc = -1;
      } else if (p.depth > 0 && p.expect_key[p.depth]) {
        snprintf(err, errlen, "%s: a mapping cannot be a key", where);
        rc = -1;
      } else if (p.depth >= MAX_DEPTH) {
        snprintf(err, errlen, "%s: nested deeper than %d levels", where, MAX_DEPTH);
        rc = -1;
      } else {
        p.depth++;
        p.expect_key[p.depth] = 1;
      }
      break;
    case YAML_MAPPING_END_EVENT:
      p.depth--;
      if (p.depth > 0) p.expect_key[p.depth] = 1;
      break;
    case YAML_SEQUENCE_START_EVENT: {
      char full[CFS_SCN_KEYLEN * 2];
      join_key(&p, p.key[p.depth], full, sizeof full);
      if (p.depth == 1 && strcmp(full, "clients") == 0 && !p.expect_key[p.depth]) {
        p.in_clients = 1;
        sc->n_clients = 0;
      } else {
        snprintf(err, errlen, "%s: '%s': lists are only allowed for 'clients'", where,
                 p.depth ? full : "(document)");
        rc = -1;
      }
      break;
    }
    case YAML_SEQUENCE_END_EVENT:
      p.in_clients = 0;
      p.expect_key[p.depth] = 1;
      break;
    case YAML_SCALAR_EVENT: {
      const char *val = (const char *)ev.data.scalar.value;
      if (p.in_clients) {
        if (sc->n_clients == CFS_SCN_MAX_CLIENTS || strlen(val) >= sizeof sc->clients[0]) {
          snprintf(err, errlen, "%s: too many clients or name too long", where);
          rc = -1;
        } else {
          snprintf(sc->clients[sc->n_clients++], sizeof sc->clients[0], "%s", val);
        }
      } else if (p.depth == 0) {
        snprintf(err, errlen, "%s: a scenario must be a mapping of keys to values", where);
        rc = -1;
      } else if (p.expect_key[p.depth]) {
        char full[CFS_SCN_KEYLEN * 2];
        join_key(&p, val, full, sizeof full);
        if (strlen(val) >= CFS_SCN_KEYLEN || !valid_key(val)) {
          snprintf(err, errlen, "%s: '%.*s' is not a valid key (letters, digits, '_', '.')", where,
                   CFS_SCN_KEYLEN, val);
          rc = -1;
        } else if (strlen(full) >= CFS_SCN_KEYLEN) {
          snprintf(err, errlen, "%s: key '%s' too long", where, full);
          rc = -1;
        } else if (note_key(&p, full, (unsigned long)ev.start_mark.line + 1, origin, err, errlen) ==
                   0) {
          snprintf(p.key[p.depth], CFS_SCN_KEYLEN, "%s", val);
          p.expect_key[p.depth] = 0;
        } else {
          rc = -1;
        }
      } else {
        char full[CFS_SCN_KEYLEN * 2];
        join_key(&p, p.key[p.depth], full, sizeof full);
        p.expect_key[p.depth] = 1;
        if (p.depth == 1 && strcmp(full, "name") == 0) {
          if (strlen(val) >= sizeof sc->name) {
            snprintf(err, errlen, "%s: name is %zu characters long; at most %zu", where,
                     strlen(val), sizeof sc->name - 1);
            rc = -1;
          }
          snprintf(sc->name, sizeof sc->name, "%s", val);
        } else if (p.depth == 1 && strcmp(full, "description") == 0) {
          /* free text, not a parameter */
        } else if (p.depth == 1 && strcmp(full, "clients") == 0) {
          snprintf(err, errlen, "%s: clients must be a list, e.g. [trajectory]", where);
          rc = -1;
        } else if (strlen(full) >= CFS_SCN_KEYLEN) {
          snprintf(err, errlen, "%s: key '%s' too long", where, full);
          rc = -1;
        } else if (*val == '\0') {
          snprintf(err, errlen, "%s: '%s' has no value", where, full);
          rc = -1;
        } else {
          rc = put_entry(sc, full, val, where, err, errlen);
        }
      }
      break;
    }
    case YAML_ALIAS_EVENT:
      snprintf(err, errlen, "%s: YAML aliases are not supported", where);
      rc = -1;
      break;
    default:
      break;
    }
    yaml_event_delete(&ev);
  }
  yaml_parser_delete(&parser);
  free(p.seen);
  if (rc != 0) cfs_scenario_free(sc); /* a failed parse leaves nothing to free */
  return rc;
}

static int read_file(const char *path, char **text, size_t *len, char *err, size_t errlen) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    snprintf(err, errlen, "%s: cannot open", path);
    return -1;
  }
  size_t cap = 4096, n = 0;
  char *buf = malloc(cap);
  while (buf) {
    size_t got = fread(buf + n, 1, cap - n, f);
    n += got;
    if (n < cap) break;
    char *b = realloc(buf, cap *= 2);
    if (!b) {
      free(buf);
      buf = NULL;
    } else {
      buf = b;
    }
  }
  int bad = ferror(f);
  fclose(f);
  if (!buf || bad) {
    free(buf);
    snprintf(err, errlen, "%s: read error", path);
    return -1;
  }
  *text = buf;
  *len = n;
  return 0;
}

static int is_file(const char *path) {
  struct stat st;
  return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static void list_dir(const char *dir, const char *prefix, char *out, size_t outlen, size_t *used) {
  DIR *d = opendir(dir);
  if (!d) return;
  struct dirent *e;
  while ((e = readdir(d)) != NULL) {
    if (e->d_name[0] == '.') continue;
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    size_t l = strlen(e->d_name);
    if (l > 5 && strcmp(e->d_name + l - 5, ".yaml") == 0) {
      if (*used < outlen)
        *used += (size_t)snprintf(out + *used, outlen - *used, "%s%s%.*s", *used ? ", " : "",
                                  prefix, (int)(l - 5), e->d_name);
    } else if (!is_file(path)) {
      char sub[256];
      snprintf(sub, sizeof sub, "%s%s/", prefix, e->d_name);
      list_dir(path, sub, out, outlen, used);
    }
  }
  closedir(d);
}

void cfs_scenario_list_builtin(char *out, size_t outlen) {
  size_t used = 0;
  out[0] = '\0';
  list_dir(cfs_scenario_dir(), "", out, outlen, &used);
}

int cfs_scenario_load(cfs_scenario *sc, const char *name_or_path, char *err, size_t errlen) {
  memset(sc, 0, sizeof *sc);
  char path[512];
  /* a name or path that does not fit is refused, never cut to a different one */
  if (strlen(name_or_path) + sizeof "/.yaml" + strlen(cfs_scenario_dir()) > sizeof path) {
    snprintf(err, errlen, "scenario '%.40s...': name or path is %zu characters long; at most %zu",
             name_or_path, strlen(name_or_path),
             sizeof path - sizeof "/.yaml" - strlen(cfs_scenario_dir()));
    return -1;
  }
  if (is_file(name_or_path)) {
    snprintf(path, sizeof path, "%s", name_or_path);
  } else {
    snprintf(path, sizeof path, "%s/%s.yaml", cfs_scenario_dir(), name_or_path);
    if (strstr(name_or_path, "..") || !is_file(path)) {
      char names[1024];
      cfs_scenario_list_builtin(names, sizeof names);
      snprintf(err, errlen,
               "unknown scenario '%s': no such file and no built-in of that name "
               "(built-in: %s)",
               name_or_path, names);
      return -1;
    }
  }
  char *text;
  size_t len;
  if (read_file(path, &text, &len, err, errlen) != 0) return -1;
  snprintf(sc->path, sizeof sc->path, "%s", path);
  int rc = cfs_scenario_parse(sc, text, len, path, err, errlen);
  free(text);
  /* without a name: key the scenario is named as it was given; one too long to be a name is
   * refused, never cut (two different long paths would log the same name) */
  if (rc == 0 && !sc->name[0]) {
    if (strlen(name_or_path) >= sizeof sc->name) {
      snprintf(err, errlen,
               "%s: has no 'name:' and its path is %zu characters, too long to be its name (at "
               "most %zu): give it a name: key",
               path, strlen(name_or_path), sizeof sc->name - 1);
      cfs_scenario_free(sc);
      return -1;
    }
    snprintf(sc->name, sizeof sc->name, "%s", name_or_path);
  }
  return rc;
}

int cfs_scenario_set(cfs_scenario *sc, const char *assignment, char *err, size_t errlen) {
  return cfs_scenario_set_at(sc, assignment, "--set", err, errlen);
}

int cfs_scenario_set_at(cfs_scenario *sc, const char *assignment, const char *where, char *err,
                        size_t errlen) {
  const char *eq = strchr(assignment, '=');
  if (!eq || eq == assignment || !eq[1]) {
    snprintf(err, errlen, "%s '%s': expected key=value", where, assignment);
    return -1;
  }
  char key[CFS_SCN_KEYLEN];
  size_t kl = (size_t)(eq - assignment);
  if (kl >= sizeof key) {
    snprintf(err, errlen, "%s '%s': key too long", where, assignment);
    return -1;
  }
  memcpy(key, assignment, kl);
  key[kl] = '\0';
  if (!valid_key(key)) {
    snprintf(err, errlen, "%s '%s': '%s' is not a valid key", where, assignment, key);
    return -1;
  }
  return put_entry(sc, key, eq + 1, where, err, errlen);
}

const char *cfs_scenario_get(const cfs_scenario *sc, const char *key) {
  int i = find_entry(sc, key);
  return i < 0 ? NULL : sc->entries[i].value;
}

static int in_section(const char *key, const char *section) {
  size_t l = strlen(section);
  if (l == 0) return strchr(key, '.') == NULL;
  return strncmp(key, section, l) == 0 && key[l] == '.';
}

int cfs_scenario_apply(const cfs_scenario *sc, const cfs_param_table *t, void *params, char *err,
                       size_t errlen) {
  cfs_params_default(t, params);
  for (size_t i = 0; i < sc->n_entries; i++) {
    const cfs_scn_entry *e = &sc->entries[i];
    int mine = cfs_params_find(t, e->key) != NULL || in_section(e->key, t->section);
    if (!mine) continue;
    char msg[400];
    if (cfs_params_set(t, params, e->key, e->value, msg, sizeof msg) != 0) {
      snprintf(err, errlen, "%s: %s", e->where, msg);
      return -1;
    }
  }
  return 0;
}

int cfs_scenario_check(const cfs_scenario *sc, const cfs_param_table *const *tables, size_t n,
                       char *err, size_t errlen) {
  for (size_t i = 0; i < sc->n_entries; i++) {
    const cfs_scn_entry *e = &sc->entries[i];
    size_t j;
    for (j = 0; j < n; j++)
      if (cfs_params_find(tables[j], e->key)) break;
    if (j == n) {
      char msg[400];
      cfs_params_unknown(tables, n, e->key, msg, sizeof msg);
      snprintf(err, errlen, "%s: %s", e->where, msg);
      return -1;
    }
  }
  return 0;
}

/* A YAML double-quoted scalar: every value reads back exactly, whatever it contains. */
static void put_quoted(FILE *f, const char *s) {
  fputc('"', f);
  for (; *s; s++) {
    unsigned char c = (unsigned char)*s;
    if (c == '"' || c == '\\')
      fprintf(f, "\\%c", c);
    else if (c < 0x20)
      fprintf(f, "\\x%02x", c);
    else
      fputc(c, f);
  }
  fputc('"', f);
}

int cfs_scenario_write(const cfs_scenario *sc, const char *path, char *err, size_t errlen) {
  FILE *f = fopen(path, "w");
  if (!f) {
    snprintf(err, errlen, "%s: cannot create", path);
    return -1;
  }
  fprintf(f, "# resolved scenario (written by cfsim; parameters flattened)\nname: ");
  put_quoted(f, sc->name);
  fprintf(f, "\nclients: [");
  for (size_t i = 0; i < sc->n_clients; i++) {
    fprintf(f, "%s", i ? ", " : "");
    put_quoted(f, sc->clients[i]);
  }
  fprintf(f, "]\n");
  for (size_t i = 0; i < sc->n_entries; i++) {
    fprintf(f, "%s: ", sc->entries[i].key);
    put_quoted(f, sc->entries[i].value);
    fputc('\n', f);
  }
  if (fclose(f) != 0) {
    snprintf(err, errlen, "%s: write error", path);
    return -1;
  }
  return 0;
}

static uint64_t fnv1a(uint64_t h, const char *s) {
  for (; *s; s++) {
    h ^= (unsigned char)*s;
    h *= 1099511628211ull;
  }
  h ^= 0xff; /* field separator */
  return h * 1099511628211ull;
}

uint64_t cfs_scenario_digest(const cfs_scenario *sc) {
  uint64_t h = fnv1a(14695981039346656037ull, sc->name);
  for (size_t i = 0; i < sc->n_clients; i++)
    h = fnv1a(h, sc->clients[i]);
  /* entries are combined order-independently: the same assignments in any order match */
  uint64_t sum = 0;
  for (size_t i = 0; i < sc->n_entries; i++)
    sum += fnv1a(fnv1a(14695981039346656037ull, sc->entries[i].key), sc->entries[i].value);
  return h ^ (sum * 0x9E3779B97F4A7C15ull);
}
