/* cfsim-toy: the toy block as its own process, the one-line main every service has. */
#include "toy_service.h"

int main(int argc, char **argv) {
  return cfs_service_main(argc, argv, &toy_service);
}
