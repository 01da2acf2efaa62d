#include "cfs_services.h"
int main(int argc, char **argv) {
  return cfs_service_main(argc, argv, &mocap_service);
}
