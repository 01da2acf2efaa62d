#ifndef CFS_TEST_PARAMS_H
#define CFS_TEST_PARAMS_H

#include "cfs_param.h"

typedef struct {
  double gain, bias;
  long hang_at_tick;
  char hang_name[CFS_PARAM_STRLEN];
} cfs_test_params;

extern const cfs_param_table cfs_test_param_table;

#endif
