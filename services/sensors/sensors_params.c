#include "sensors_params.h"

#include <string.h>

static const cfs_param_def sensors_defs[] = {
    CFS_PARAM_D(sensors_params, gravity, "sensors.gravity", 9.81,
                "gravity the accelerometer adds in the body frame, m/s^2"),
    CFS_PARAM_D(sensors_params, rate_hz, "sensors.rate_hz", 240.0,
                "IMU rate; velocity is differentiated over 1/rate_hz, Hz"),
};

const cfs_param_table sensors_param_table = {
    "sensors", sensors_defs, sizeof sensors_defs / sizeof sensors_defs[0], sizeof(sensors_params)};

static void params_fill_defaults(const cfs_param_table *t, void *params) {
  for (size_t i = 0; i < t->n_defs; i++) {
    const cfs_param_def *d = &t->defs[i];
    char *field = (char *)params + d->offset;
    if (d->type == CFS_PARAM_DOUBLE) {
      memcpy(field, &d->def, sizeof(double));
    } else if (d->type == CFS_PARAM_INT) {
      const long v = (long)d->def;
      memcpy(field, &v, sizeof v);
    } else if (d->type == CFS_PARAM_ENUM) {
      const int v = (int)d->def;
      memcpy(field, &v, sizeof v);
    } else {
      strncpy(field, d->def_str ? d->def_str : "", CFS_PARAM_STRLEN - 1);
      field[CFS_PARAM_STRLEN - 1] = '\0';
    }
  }
}

void sensors_params_default(sensors_params *p) {
  memset(p, 0, sizeof *p);
  params_fill_defaults(&sensors_param_table, p);
}
