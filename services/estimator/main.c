#include "cfs_services.h"
int main(int argc, char **argv) {
  return cfs_service_main(argc, argv, &estimator_service);
}
