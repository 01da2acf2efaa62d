/* Compiles: a model library's file with the headers models may use (the guard lets them by). */
#include "cfs_param.h"
#include "cfs_units.h"
int model_guard_probe_plain(void) {
  return (int)sizeof(cfs_param_def) > 0;
}
