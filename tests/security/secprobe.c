/* cfsim-secprobe: an outsider (or a participant with too few rights) trying to take part in a
 * cfsim run, for the --secure tests. With the DDS configuration of CYCLONEDDS_URI it creates a
 * participant, readers and writers of the topics it is told, and for --seconds counts what it
 * can see: other participants, their publications, the samples of each read topic, and the
 * readers each of its writers reaches (it writes a zeroed sample every 10 ms). Then it prints
 *
 *   secprobe LABEL: participants N               (their announcements: plain by the standard)
 *   secprobe LABEL: publications N               (discovered topics of other participants)
 *   secprobe LABEL: read TOPIC samples N
 *   secprobe LABEL: write TOPIC matched_readers N written N
 *   secprobe LABEL: refused: ...                      (an endpoint security did not allow)
 *
 * Exit status: 0 every endpoint was created; 4 one was refused (the others were still probed);
 * 5 the participant itself was refused (the reason, Cyclone's included, on stderr); 2 usage. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfs_node.h"
#include "cfs_qos.h"
#include "cfs_time.h"
#include "cfs_types.h"
#include "cfs_version.h"

#define ME "secprobe"
#define MAX_ENDPOINTS 16

typedef struct {
  char topic[64]; /* without the cfsim_ prefix */
  int writer;
  dds_entity_t entity;
  const cfs_type_info *type; /* data topics */
  long samples;              /* read, or written */
} probe_endpoint;

/* The type of a topic: the per-tick data topics and the control topics of the protocol. */
static const dds_topic_descriptor_t *topic_type(const char *topic, const cfs_type_info **data) {
  static const struct {
    const char *topic, *type;
  } data_topics[] = {{"state", "State"},       {"imu", "Imu"},        {"attitude", "Attitude"},
                     {"setpoint", "Setpoint"}, {"motors", "Motors"},  {"chain_a", "Scalar"},
                     {"chain_b", "Scalar"},    {"chain_c", "Scalar"}, {"chain_d", "Scalar"}};
  static const struct {
    const char *topic;
    const dds_topic_descriptor_t *desc;
  } control_topics[] = {{"registration", &cfsim_Registration_desc},
                        {"start", &cfsim_Start_desc},
                        {"grant", &cfsim_Grant_desc},
                        {"progress", &cfsim_Progress_desc},
                        {"stop", &cfsim_Stop_desc},
                        {"abort", &cfsim_Abort_desc}};
  *data = NULL;
  /* a data topic's log stream (log_state) and thinned streams (state_every5) carry its type */
  char base[64];
  snprintf(base, sizeof base, "%s", strncmp(topic, "log_", 4) == 0 ? topic + 4 : topic);
  char *every = strstr(base, "_every");
  if (every) *every = '\0';
  for (size_t i = 0; i < sizeof data_topics / sizeof data_topics[0]; i++)
    if (strcmp(base, data_topics[i].topic) == 0) {
      *data = cfs_type_find(data_topics[i].type);
      return *data ? (*data)->desc : NULL;
    }
  for (size_t i = 0; i < sizeof control_topics / sizeof control_topics[0]; i++)
    if (strcmp(topic, control_topics[i].topic) == 0) return control_topics[i].desc;
  return NULL;
}

/* Take everything a reader holds; returns the number of valid samples. */
static long take_all(dds_entity_t reader) {
  long n = 0;
  for (;;) {
    void *buf[32] = {NULL};
    dds_sample_info_t info[32];
    dds_return_t got = dds_take(reader, buf, info, 32, 32);
    if (got <= 0) return n;
    for (int i = 0; i < got; i++)
      n += info[i].valid_data;
    dds_return_loan(reader, buf, got);
  }
}

static void usage(FILE *out) {
  fprintf(out, "usage: cfsim-secprobe --label LABEL [--read TOPIC]... [--write TOPIC]...\n"
               "                      [--seconds S]\n"
               "  TOPIC without the cfsim_ prefix: state, setpoint, ..., chain_a, grant, ...\n"
               "  (writes: data topics only)\n");
}

int main(int argc, char **argv) {
  /* -h, --help and --version, the same in every cfsim program */
  int standard = cfs_version_standard_options(argc, argv, "cfsim-secprobe", usage);
  if (standard >= 0) return standard;
  const char *label = NULL;
  double seconds = 2.0;
  probe_endpoint ep[MAX_ENDPOINTS];
  int n_ep = 0;
  static const struct option opts[] = {{"label", required_argument, 0, 'l'},
                                       {"read", required_argument, 0, 'r'},
                                       {"write", required_argument, 0, 'w'},
                                       {"seconds", required_argument, 0, 's'},
                                       {0, 0, 0, 0}};
  int c;
  while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
    if (c == 'l') {
      label = optarg;
    } else if (c == 's') {
      char *end;
      seconds = strtod(optarg, &end);
      if (*end || seconds <= 0 || seconds > 600) {
        fprintf(stderr, ME ": --seconds '%s': expected 0 < S <= 600\n", optarg);
        return 2;
      }
    } else if ((c == 'r' || c == 'w') && n_ep < MAX_ENDPOINTS) {
      probe_endpoint *e = &ep[n_ep++];
      memset(e, 0, sizeof *e);
      snprintf(e->topic, sizeof e->topic, "%s", optarg);
      e->writer = c == 'w';
    } else {
      usage(stderr);
      return 2;
    }
  }
  if (!label || optind != argc) {
    usage(stderr);
    return 2;
  }
  for (int i = 0; i < n_ep; i++) {
    const dds_topic_descriptor_t *d = topic_type(ep[i].topic, &ep[i].type);
    if (!d || (ep[i].writer && !ep[i].type)) {
      fprintf(stderr, ME " %s: unknown %s topic '%s'\n", label, ep[i].writer ? "data" : "",
              ep[i].topic);
      return 2;
    }
  }

  char err[1200];
  dds_entity_t dp = cfs_dds_participant(err, sizeof err);
  if (dp < 0) {
    fprintf(stderr, ME " %s: participant refused: %s\n", label, err);
    return 5;
  }
  int refused = 0;
  dds_entity_t r_part = dds_create_reader(dp, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, NULL, NULL);
  dds_entity_t r_pub = dds_create_reader(dp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, NULL, NULL);
  if (r_part < 0 || r_pub < 0) {
    fprintf(stderr, ME " %s: cannot read the built-in discovery topics\n", label);
    dds_delete(dp);
    return 1;
  }
  for (int i = 0; i < n_ep; i++) {
    probe_endpoint *e = &ep[i];
    char full[80];
    snprintf(full, sizeof full, "cfsim_%s", e->topic);
    const cfs_type_info *ti;
    dds_entity_t t = dds_create_topic(dp, topic_type(e->topic, &ti), full, NULL, NULL);
    dds_qos_t *q =
        ti ? cfs_qos_data(1.0, e->writer ? label : NULL, e->writer) : cfs_qos_control(1.0);
    e->entity = t < 0       ? t
                : e->writer ? dds_create_writer(dp, t, q, NULL)
                            : dds_create_reader(dp, t, q, NULL);
    dds_delete_qos(q);
    if (e->entity < 0) {
      printf(ME " %s: refused: cannot create the %s of %s: %s\n", label,
             t < 0       ? "topic"
             : e->writer ? "writer"
                         : "reader",
             full, dds_strretcode(e->entity));
      refused = 1;
    }
  }

  /* participants and publications: each instance seen once, our own excluded */
  dds_guid_t self;
  if (dds_get_guid(dp, &self) != DDS_RETCODE_OK) memset(&self, 0, sizeof self);
  long participants = 0, publications = 0;
  double end = cfs_now_s() + seconds;
  int64_t tick = 0;
  while (cfs_now_s() < end) {
    for (int i = 0; i < n_ep; i++) {
      probe_endpoint *e = &ep[i];
      if (e->entity < 0) continue;
      if (!e->writer) {
        e->samples += take_all(e->entity);
        continue;
      }
      void *sample = calloc(1, e->type->size);
      if (!sample) return 1;
      cfs_sample_stamp(e->type, sample, 0, tick);
      if (dds_write(e->entity, sample) == DDS_RETCODE_OK) e->samples++;
      free(sample);
    }
    tick++;
    void *buf[16] = {NULL};
    dds_sample_info_t info[16];
    dds_return_t got = dds_take(r_part, buf, info, 16, 16);
    for (int i = 0; i < got; i++) {
      const dds_builtintopic_participant_t *p = buf[i];
      if (info[i].valid_data && memcmp(&p->key, &self, sizeof self) != 0) participants++;
    }
    if (got > 0) dds_return_loan(r_part, buf, got);
    memset(buf, 0, sizeof buf);
    got = dds_take(r_pub, buf, info, 16, 16);
    for (int i = 0; i < got; i++) {
      const dds_builtintopic_endpoint_t *p = buf[i];
      if (info[i].valid_data && memcmp(&p->participant_key, &self, sizeof self) != 0)
        publications++;
    }
    if (got > 0) dds_return_loan(r_pub, buf, got);
    dds_sleepfor(DDS_MSECS(10));
  }

  printf(ME " %s: participants %ld\n" ME " %s: publications %ld\n", label, participants, label,
         publications);
  for (int i = 0; i < n_ep; i++) {
    probe_endpoint *e = &ep[i];
    if (e->entity < 0) continue;
    if (e->writer) {
      dds_publication_matched_status_t st;
      uint32_t matched = 0;
      if (dds_get_publication_matched_status(e->entity, &st) == DDS_RETCODE_OK)
        matched = st.total_count;
      printf(ME " %s: write %s matched_readers %u written %ld\n", label, e->topic, matched,
             e->samples);
    } else {
      printf(ME " %s: read %s samples %ld\n", label, e->topic, e->samples);
    }
  }
  fflush(stdout);
  dds_delete(dp);
  return refused ? 4 : 0;
}
