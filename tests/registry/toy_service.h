/* The toy block of toy_service.c (tests/registry). */
#ifndef TOY_SERVICE_H
#define TOY_SERVICE_H

#include "cfs_services.h"

extern const cfs_service toy_service;

#endif
