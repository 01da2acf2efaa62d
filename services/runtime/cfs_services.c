#include "cfs_services.h"

#include <string.h>

const cfs_service *cfs_service_find(const char *role) {
  static const cfs_service *const all[] = {&physics_service,  &controller_service,
                                           &sensors_service,  &estimator_service,
                                           &odemodel_service, &trajectory_service};
  for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
    if (strcmp(all[i]->role, role) == 0) return all[i];
  return NULL;
}
