/* cfs_units: angle conversions, defined once for every module. */
#ifndef CFS_UNITS_H
#define CFS_UNITS_H

#define CFS_PI 3.14159265358979323846
#define CFS_RAD_TO_DEG (180.0 / CFS_PI)
#define CFS_DEG_TO_RAD (CFS_PI / 180.0)

#endif
