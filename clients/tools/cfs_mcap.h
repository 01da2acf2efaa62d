/* cfs_mcap: a small writer of MCAP files (the container Foxglove opens), written from the
 * format's public specification.
 *
 * The file: magic, Header, the Schema and Channel records, then the messages in zstd-compressed
 * Chunks of about CFS_MCAP_CHUNK_BYTES, each followed by one Message Index per channel it holds;
 * Data End (with the data section's CRC32); the summary (Schemas, Channels, Statistics, Chunk
 * Indexes, each group found through a Summary Offset record); Footer (with the summary's CRC32)
 * and the magic again. Readers can therefore seek by time and topic without a full scan.
 *
 * Every call reports failure with -1 and a message naming the file (cfs_mcap_error); after a
 * failure every later call fails too. */
#ifndef CFS_MCAP_H
#define CFS_MCAP_H

#include <stddef.h>
#include <stdint.h>

#define CFS_MCAP_CHUNK_BYTES (1u << 20) /* uncompressed records per chunk */
#define CFS_MCAP_MAX_CHANNELS 256
#define CFS_MCAP_MAX_SCHEMAS 64

typedef struct cfs_mcap_writer cfs_mcap_writer;

/* Creates (truncates) path and writes the magic and the Header. NULL with err set. */
cfs_mcap_writer *cfs_mcap_open(const char *path, const char *library, char *err, size_t errlen);

/* Adds a schema (encoding "omgidl", "jsonschema", ...); returns its id (1, 2, ...) or -1. */
int cfs_mcap_add_schema(cfs_mcap_writer *w, const char *name, const char *encoding,
                        const void *data, size_t size);

/* Adds a channel for schema_id (0: none); returns its id (0, 1, ...) or -1. */
int cfs_mcap_add_channel(cfs_mcap_writer *w, int schema_id, const char *topic,
                         const char *message_encoding);

/* Appends one message to the open chunk (log time = publish time, nanoseconds). 0 or -1. */
int cfs_mcap_write(cfs_mcap_writer *w, int channel_id, uint32_t sequence, uint64_t log_time_ns,
                   const void *data, size_t size);

const char *cfs_mcap_error(const cfs_mcap_writer *w);

/* Writes the last chunk, the summary and the footer, and closes. Always frees w. On any
 * failure (also an earlier one) returns -1 with err set and removes the file. */
int cfs_mcap_close(cfs_mcap_writer *w, char *err, size_t errlen);

/* Drops the file being written (after an error elsewhere) and frees w. */
void cfs_mcap_abandon(cfs_mcap_writer *w);

#endif
