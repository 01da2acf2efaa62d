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

int cfs_params_set(const cfs_param_table *t, void *params, const char *key, const char *value,
                   char *err, size_t errlen) {
  const cfs_param_def *d = cfs_params_find(t, key);
  if (!d) {
    snprintf(err, errlen, "unknown parameter '%s'", key);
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
    *(double *)f = v;
    return 0;
  }
  case CFS_PARAM_INT: {
    long v = strtol(value, &end, 10);
    if (end == value || *end != '\0' || errno == ERANGE) {
      snprintf(err, errlen, "parameter '%s': '%s' is not an integer", key, value);
      return -1;
    }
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
