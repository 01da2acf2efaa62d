#include "cfs_services.h"

#include <string.h>

CFS_SERVICE_REGISTRY(CFS_SERVICE_DEFINE)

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
