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

/* Valid values of a DOUBLE or INT parameter: min..max, both inclusive unless open says
 * otherwise (CFS_PARAM_MIN_OPEN: v > min; CFS_PARAM_MAX_OPEN: v < max). A DOUBLE must also be
 * finite. Out-of-range values are refused wherever a value is set (scenario, --set), so the
 * launcher refuses a run before it starts anything and every program refuses on its own. */
enum { CFS_PARAM_MIN_OPEN = 1, CFS_PARAM_MAX_OPEN = 2 };
typedef struct {
  double min, max;
  int open; /* CFS_PARAM_MIN_OPEN | CFS_PARAM_MAX_OPEN */
} cfs_param_range;

typedef struct {
  const char *key; /* full scenario key, "physics.mass" */
  cfs_param_type type;
  size_t offset;              /* offsetof(field) in the params struct */
  double def;                 /* default for DOUBLE, INT and ENUM (index) */
  const char *def_str;        /* default for STRING */
  const char *const *choices; /* ENUM: NULL-terminated names */
  const char *help;           /* meaning and unit */
  cfs_param_range range;      /* DOUBLE and INT: the valid values */
} cfs_param_def;

typedef struct {
  const char *section; /* "physics" */
  const cfs_param_def *defs;
  size_t n_defs;
  size_t struct_size;
} cfs_param_table;

/* A range is written in parentheses, (min, max) for min <= v <= max, or (min, max, open) with
 * CFS_PARAM_MIN_OPEN and/or CFS_PARAM_MAX_OPEN: the parentheses keep it one macro argument
 * through the tables' own wrapper macros. */
#define CFS_PARAM_RANGE_(min, max, open, ...)                                                      \
  { min, max, open }
#define CFS_PARAM_RANGE(...) CFS_PARAM_RANGE_(__VA_ARGS__, 0, 0)
#define CFS_PARAM_D(st, field, key, def, range, help)                                              \
  { key, CFS_PARAM_DOUBLE, offsetof(st, field), def, NULL, NULL, help, CFS_PARAM_RANGE range }
#define CFS_PARAM_I(st, field, key, def, range, help)                                              \
  { key, CFS_PARAM_INT, offsetof(st, field), def, NULL, NULL, help, CFS_PARAM_RANGE range }
#define CFS_PARAM_E(st, field, key, def, choices, help)                                            \
  {                                                                                                \
    key, CFS_PARAM_ENUM, offsetof(st, field), def, NULL, choices, help, {                          \
      0, 0, 0                                                                                      \
    }                                                                                              \
  }
#define CFS_PARAM_S(st, field, key, def, help)                                                     \
  {                                                                                                \
    key, CFS_PARAM_STRING, offsetof(st, field), 0, def, NULL, help, {                              \
      0, 0, 0                                                                                      \
    }                                                                                              \
  }

/* Fill every field of a params struct from the table defaults. */
void cfs_params_default(const cfs_param_table *t, void *params);

/* Set one field from text. Returns 0, or -1 with err naming the key and what was wrong
 * (unknown key in this table, not a number, not one of the choices). */
int cfs_params_set(const cfs_param_table *t, void *params, const char *key, const char *value,
                   char *err, size_t errlen);

/* Find the definition of key in t, or NULL. */
const cfs_param_def *cfs_params_find(const cfs_param_table *t, const char *key);

/* 0 if v lies in def's range (and is finite); else -1 with err saying what the value must be:
 * "physics.mass = 0: must be > 0 (vehicle mass, kg)". Non-numeric types always pass. */
int cfs_params_check_range(const cfs_param_def *def, double v, const char *text, char *err,
                           size_t errlen);

/* def's valid values as text: "[0, 10]", "(0, 10]", a choice list for ENUM, "" for STRING. */
void cfs_params_format_range(const cfs_param_def *def, char *out, size_t outlen);

/* def's unit by the tables' convention, help = "meaning, unit" or "meaning [unit]": the last
 * comma-separated part when it is short and plain, or the trailing bracket; "" when the help
 * names none (a count, a flag, a choice). */
void cfs_params_unit(const cfs_param_def *def, char *out, size_t outlen);

/* The key of tables[0..n) nearest to key by edit distance, if near enough to be a likely typo
 * (at most a quarter of its length, and at least 2, edits away); else NULL. */
const char *cfs_params_nearest(const cfs_param_table *const *tables, size_t n, const char *key);

/* "unknown parameter 'KEY'", with " (did you mean 'NEAREST'?)" when one is near. */
void cfs_params_unknown(const cfs_param_table *const *tables, size_t n, const char *key, char *err,
                        size_t errlen);

/* Format the current value of def in params as text ("%.17g" for doubles). */
void cfs_params_format(const cfs_param_def *def, const void *params, char *out, size_t outlen);

#endif
