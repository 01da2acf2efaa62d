#include "cfs_services.h"

#include <string.h>

/* Each <role>_service is defined in its own adapter library (generated from its registry line by
 * services/runtime/CMakeLists.txt), so that a service's program links that service alone. */
#define SERVICE_ADDRESS(role, ...) &role##_service,
static const cfs_service *const all[] = {CFS_SERVICE_REGISTRY(SERVICE_ADDRESS)};
#undef SERVICE_ADDRESS

const cfs_service *const *cfs_services_all(size_t *n) {
  *n = sizeof all / sizeof all[0];
  return all;
}

const cfs_service *cfs_service_find(const char *role) {
  for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
    if (strcmp(all[i]->role, role) == 0) return all[i];
  return NULL;
}
