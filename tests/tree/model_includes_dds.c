/* Must not compile: a model library's file that includes Cyclone's header (tree.model_without_dds).
 */
#include <dds/dds.h>
int model_guard_probe(void) {
  return 0;
}
