/* Must not compile: a model library's file that reaches the IDL types through a runtime header
 * (tree.model_without_idl_types). */
#include "cfs_types.h"
int model_guard_probe_types(void) {
  return 0;
}
