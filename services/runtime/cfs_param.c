/* cfs_param: defaults, text parsing and formatting for parameter tables. */
#include "cfs_param.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void *field_ptr(void *params, const cfs_param_def *d) {
  return (char *)params + d->offset;
}

void cfs_params_default(const cfs_param_table *t, void *params) {
  for (size_t i = 0; i < t->n_defs; i++) {
    const cfs_param_def *d = &t->defs[i];
    void *f = field_ptr(params, d);
    switch (d->type) {
    case CFS_PARAM_DOUBLE:
      *(double *)f = d->def;
      break;
    case CFS_PARAM_INT:
      *(long *)f = (long)d->def;
      break;
    case CFS_PARAM_ENUM:
      *(int *)f = (int)d->def;
      break;
    case CFS_PARAM_STRING:
      snprintf((char *)f, CFS_PARAM_STRLEN, "%s", d->def_str ? d->def_str : "");
      break;
    }
  }
}

const cfs_param_def *cfs_params_find(const cfs_param_table *t, const char *key) {
  for (size_t i = 0; i < t->n_defs; i++)
    if (strcmp(t->defs[i].key, key) == 0) return &t->defs[i];
  return NULL;
}

static void list_choices(const cfs_param_def *d, char *out, size_t outlen) {
  size_t used = 0;
  out[0] = '\0';
  for (const char *const *c = d->choices; c && *c && used < outlen; c++)
    used += (size_t)snprintf(out + used, outlen - used, "%s%s", c == d->choices ? "" : ", ", *c);
}

int cfs_params_check_range(const cfs_param_def *d, double v, const char *text, char *err,
                           size_t errlen) {
  if (d->type != CFS_PARAM_DOUBLE && d->type != CFS_PARAM_INT) return 0;
  const cfs_param_range *r = &d->range;
  const char *need = NULL;
  double bound = 0;
  if (!isfinite(v)) {
    snprintf(err, errlen, "%s = %s: must be a finite number (%s)", d->key, text, d->help);
    return -1;
  }
  if ((r->open & CFS_PARAM_MIN_OPEN) ? !(v > r->min) : !(v >= r->min)) {
    need = (r->open & CFS_PARAM_MIN_OPEN) ? ">" : ">=";
    bound = r->min;
  } else if ((r->open & CFS_PARAM_MAX_OPEN) ? !(v < r->max) : !(v <= r->max)) {
    need = (r->open & CFS_PARAM_MAX_OPEN) ? "<" : "<=";
    bound = r->max;
  }
  if (!need) return 0;
  snprintf(err, errlen, "%s = %s: must be %s %.10g (%s)", d->key, text, need, bound, d->help);
  return -1;
}

void cfs_params_format_range(const cfs_param_def *d, char *out, size_t outlen) {
  const cfs_param_range *r = &d->range;
  switch (d->type) {
  case CFS_PARAM_DOUBLE:
  case CFS_PARAM_INT:
    snprintf(out, outlen, "%c%.10g, %.10g%c", (r->open & CFS_PARAM_MIN_OPEN) ? '(' : '[', r->min,
             r->max, (r->open & CFS_PARAM_MAX_OPEN) ? ')' : ']');
    break;
  case CFS_PARAM_ENUM:
    list_choices(d, out, outlen);
    break;
  case CFS_PARAM_STRING:
    snprintf(out, outlen, "text, at most %d characters", CFS_PARAM_STRLEN - 1);
    break;
  }
}

void cfs_params_unit(const cfs_param_def *d, char *out, size_t outlen) {
  out[0] = '\0';
  if (d->type != CFS_PARAM_DOUBLE && d->type != CFS_PARAM_INT) return;
  const char *h = d->help;
  size_t len = strlen(h);
  if (len > 2 && h[len - 1] == ']') {
    const char *open = strrchr(h, '[');
    if (open) snprintf(out, outlen, "%.*s", (int)(h + len - 1 - open - 1), open + 1);
    return;
  }
  const char *comma = NULL;
  for (const char *c = h; (c = strstr(c, ", ")) != NULL; c += 2)
    comma = c;
  if (!comma) return;
  const char *unit = comma + 2;
  /* a remark after the comma ("0 = none", "1 on, 0 off", a sentence) is no unit */
  if (strlen(unit) > 24 || strpbrk(unit, ":;=<>") || strstr(unit, "(0") || strstr(unit, " or "))
    return;
  snprintf(out, outlen, "%s", unit);
}

/* Levenshtein distance, one row at a time; keys are short (CFS_SCN_KEYLEN). */
static size_t edit_distance(const char *a, const char *b) {
  size_t la = strlen(a), lb = strlen(b);
  if (la > 127 || lb > 127) return (size_t)-1;
  size_t row[128];
  for (size_t j = 0; j <= lb; j++)
    row[j] = j;
  for (size_t i = 1; i <= la; i++) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= lb; j++) {
      size_t up = row[j];
      size_t best = diag + (a[i - 1] != b[j - 1]);
      if (up + 1 < best) best = up + 1;
      if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
      row[j] = best;
      diag = up;
    }
  }
  return row[lb];
}

const char *cfs_params_nearest(const cfs_param_table *const *tables, size_t n, const char *key) {
  size_t limit = strlen(key) / 4, best_d = (size_t)-1;
  if (limit < 2) limit = 2;
  const char *best = NULL;
  for (size_t t = 0; t < n; t++)
    for (size_t i = 0; i < tables[t]->n_defs; i++) {
      size_t d = edit_distance(key, tables[t]->defs[i].key);
      if (d < best_d) {
        best_d = d;
        best = tables[t]->defs[i].key;
      }
    }
  return best_d <= limit ? best : NULL;
}

void cfs_params_unknown(const cfs_param_table *const *tables, size_t n, const char *key, char *err,
                        size_t errlen) {
  const char *near = cfs_params_nearest(tables, n, key);
  if (near)
    snprintf(err, errlen, "unknown parameter '%s' (did you mean '%s'?)", key, near);
  else
    snprintf(err, errlen, "unknown parameter '%s'", key);
}

int cfs_params_set(const cfs_param_table *t, void *params, const char *key, const char *value,
                   char *err, size_t errlen) {
  const cfs_param_def *d = cfs_params_find(t, key);
  if (!d) {
    cfs_params_unknown(&t, 1, key, err, errlen);
    return -1;
  }
  void *f = field_ptr(params, d);
  char *end = NULL;
  errno = 0;
  switch (d->type) {
  case CFS_PARAM_DOUBLE: {
    double v = strtod(value, &end);
    if (end == value || *end != '\0' || errno == ERANGE || !isfinite(v)) {
      snprintf(err, errlen, "parameter '%s': '%s' is not a finite number", key, value);
      return -1;
    }
    if (cfs_params_check_range(d, v, value, err, errlen) != 0) return -1;
    *(double *)f = v;
    return 0;
  }
  case CFS_PARAM_INT: {
    long v = strtol(value, &end, 10);
    if (end == value || *end != '\0' || errno == ERANGE) {
      snprintf(err, errlen, "parameter '%s': '%s' is not an integer", key, value);
      return -1;
    }
    if (cfs_params_check_range(d, (double)v, value, err, errlen) != 0) return -1;
    *(long *)f = v;
    return 0;
  }
  case CFS_PARAM_ENUM:
    for (int i = 0; d->choices && d->choices[i]; i++) {
      if (strcmp(d->choices[i], value) == 0) {
        *(int *)f = i;
        return 0;
      }
    }
    {
      char choices[256];
      list_choices(d, choices, sizeof choices);
      snprintf(err, errlen, "parameter '%s': '%s' is not one of: %s", key, value, choices);
    }
    return -1;
  case CFS_PARAM_STRING:
    if (strlen(value) >= CFS_PARAM_STRLEN) {
      snprintf(err, errlen, "parameter '%s': value longer than %d characters", key,
               CFS_PARAM_STRLEN - 1);
      return -1;
    }
    snprintf((char *)f, CFS_PARAM_STRLEN, "%s", value);
    return 0;
  }
  snprintf(err, errlen, "parameter '%s': bad table entry", key);
  return -1;
}

void cfs_params_format(const cfs_param_def *d, const void *params, char *out, size_t outlen) {
  const void *f = (const char *)params + d->offset;
  switch (d->type) {
  case CFS_PARAM_DOUBLE:
    snprintf(out, outlen, "%.17g", *(const double *)f);
    break;
  case CFS_PARAM_INT:
    snprintf(out, outlen, "%ld", *(const long *)f);
    break;
  case CFS_PARAM_ENUM:
    snprintf(out, outlen, "%s", d->choices[*(const int *)f]);
    break;
  case CFS_PARAM_STRING:
    snprintf(out, outlen, "%s", (const char *)f);
    break;
  }
}
