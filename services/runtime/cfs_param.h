/* cfs_param: parameter tables.
 *
 * Every model constant lives in a plain params struct; a table of cfs_param_def describes each
 * field (scenario key, type, default, unit) so scenarios and --set can override it by name.
 * This header has no DDS and no allocation: model code may include it freely. */
#ifndef CFS_PARAM_H
#define CFS_PARAM_H

#include <stddef.h>

typedef enum {
  CFS_PARAM_DOUBLE, /* double field */
  CFS_PARAM_INT,    /* long field */
  CFS_PARAM_ENUM,   /* int field holding the index into choices */
  CFS_PARAM_STRING  /* char[CFS_PARAM_STRLEN] field */
} cfs_param_type;

#define CFS_PARAM_STRLEN 64

typedef struct {
  const char *key; /* full scenario key, "physics.mass" */
  cfs_param_type type;
  size_t offset;              /* offsetof(field) in the params struct */
  double def;                 /* default for DOUBLE, INT and ENUM (index) */
  const char *def_str;        /* default for STRING */
  const char *const *choices; /* ENUM: NULL-terminated names */
  const char *help;           /* meaning and unit */
} cfs_param_def;

typedef struct {
  const char *section; /* "physics" */
  const cfs_param_def *defs;
  size_t n_defs;
  size_t struct_size;
} cfs_param_table;

#define CFS_PARAM_D(st, field, key, def, help)                                                     \
  { key, CFS_PARAM_DOUBLE, offsetof(st, field), def, NULL, NULL, help }
#define CFS_PARAM_I(st, field, key, def, help)                                                     \
  { key, CFS_PARAM_INT, offsetof(st, field), def, NULL, NULL, help }
#define CFS_PARAM_E(st, field, key, def, choices, help)                                            \
  { key, CFS_PARAM_ENUM, offsetof(st, field), def, NULL, choices, help }
#define CFS_PARAM_S(st, field, key, def, help)                                                     \
  { key, CFS_PARAM_STRING, offsetof(st, field), 0, def, NULL, help }

/* Fill every field of a params struct from the table defaults. */
void cfs_params_default(const cfs_param_table *t, void *params);

/* Set one field from text. Returns 0, or -1 with err naming the key and what was wrong
 * (unknown key in this table, not a number, not one of the choices). */
int cfs_params_set(const cfs_param_table *t, void *params, const char *key, const char *value,
                   char *err, size_t errlen);

/* Find the definition of key in t, or NULL. */
const cfs_param_def *cfs_params_find(const cfs_param_table *t, const char *key);

/* Format the current value of def in params as text ("%.17g" for doubles). */
void cfs_params_format(const cfs_param_def *def, const void *params, char *out, size_t outlen);

#endif
