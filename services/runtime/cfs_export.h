/* cfs_export: a run log as rows in the paper's layout (one row per 240 Hz step).
 *
 * Row m = 1..rows sits at base tick m * base_rate_hz / 240 and time m / 240 s. It holds the
 * latest "state" sample of the vehicle whose tick is at most that row's tick (zero-order hold,
 * as the paper's CSV does: a 50 Hz object shows state floor(5m/24) in row m), and the latest
 * "setpoint" target the same way.
 *
 * How many rows: with a trailer, up to min(end_tick, last_complete_tick); a log without a
 * trailer (cut short or corrupt) stops at the newest state sample of its valid prefix, so no
 * row repeats a state past the point the log can vouch for. */
#ifndef CFS_EXPORT_H
#define CFS_EXPORT_H

#include <stddef.h>
#include <stdint.h>

#define CFS_EXPORT_ROW_HZ 240

typedef struct {
  size_t rows;
  double *time_s;
  double *x, *y, *z;                      /* state pos_m, m */
  double *roll_deg, *pitch_deg, *yaw_deg; /* state rpy_deg */
  int has_target;                         /* 1 if any setpoint carried target_pos_m */
  double *target_x, *target_y, *target_z; /* setpoint target_pos_m, m; NaN before the first */
  uint32_t base_rate_hz;
  int64_t ticks_per_row; /* base_rate_hz / 240 */
  int complete;          /* 1 if the log ended with its trailer */
  int cut_short;         /* no trailer because the file just ends (a crash cut it), not damage */
  uint64_t samples_read; /* samples in the valid prefix */
  size_t valid_bytes;    /* length of the valid prefix */
  double *storage;       /* one block behind every array above; freed by cfs_export_rows_free */
} cfs_export_rows;

/* Loads the rows of one vehicle. Returns 0 for a complete log, 1 for a log without a valid
 * trailer (rows hold its valid prefix; err says "truncated, using the N samples before byte X"
 * and why), or -1 with err set and nothing to free. */
int cfs_export_load_rows(const char *log_path, uint32_t vehicle, cfs_export_rows *out, char *err,
                         size_t errlen);

void cfs_export_rows_free(cfs_export_rows *rows);

/* Writes vehicle 0 as CSV: header "time_s,x,y,z,roll_deg,pitch_deg,yaw_deg", values "%.17g"
 * (round-trips every double). Same return codes as cfs_export_load_rows, except that a log
 * without trailer gives 1 only when it is cut short (a crash: the rows up to its last complete
 * tick are all there is) and 2 when it is damaged; on -1 no file is left behind. A run that
 * ended before its first row, by a crash at start-up (an empty file: the recorder had not
 * written its header yet; or a header and no row) or by an abort the recorder logged, gives the
 * header line alone and 1, with err saying where and why the log ends. */
int cfs_export_paper_csv(const char *log_path, const char *csv_path, char *err, size_t errlen);

#endif
