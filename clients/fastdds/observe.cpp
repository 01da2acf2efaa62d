// cfsim-fastdds-observe: a Fast DDS program watching a cfsim run. It prints who registered,
// the run's Start, the last grant, every state sample's pose, and the run's Stop or Abort.
// Control topics are transient-local, so an observer started mid-run still gets the
// registrations, the Start and the current grant, then live state samples.
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <getopt.h>
#include <algorithm>
#include <set>
#include <string>

#include "cfsimPubSubTypes.h"
#include "fdds_dds.hpp"
#include "cfs_version.h"

namespace fd = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

const char *kMe = "cfsim-fastdds-observe";

void usage(FILE *out) {
  std::fprintf(out,
               "usage: cfsim-fastdds-observe [--domain N] [--timeout S] [--every K]\n"
               "  Prints the registrations, Start, grant, state poses and Stop/Abort of the cfsim\n"
               "  run on DDS domain N (default 0), over UDP on 127.0.0.1. Exits 0 at the run's\n"
               "  Stop, 3 at its Abort, 1 when nothing ends the run within S s (default 120).\n"
               "  --every K prints every K-th state sample of each vehicle (default 1).\n");
}

struct Readers {
  fd::DataReader *registration, *start, *grant, *stop, *abort, *state;
};

void print_registrations(fd::DataReader *r, std::set<std::string> *names) {
  cfsim::Registration s;
  fd::SampleInfo info;
  while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    names->insert(s.name());
    std::string reads;
    for (const auto &t : s.reads())
      reads += (reads.empty() ? "" : ",") + t;
    std::string writes;
    for (const auto &w : s.writes())
      writes += (writes.empty() ? "" : ",") + w.topic();
    std::printf("registration name=%s role=%s vehicles=%zu reads=%s writes=%s type_hash=%016llx "
                "pid=%d\n",
                s.name().c_str(), s.role().c_str(), s.vehicles().size(),
                reads.empty() ? "-" : reads.c_str(), writes.empty() ? "-" : writes.c_str(),
                (unsigned long long)s.type_hash(), (int)s.pid());
  }
}

// Returns true once a Start was printed; writers gets every topic's writer.
bool print_start(fd::DataReader *r, std::set<std::string> *writers) {
  bool seen = false;
  cfsim::Start s;
  fd::SampleInfo info;
  while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    std::printf("start run_id=%s seed=%llu end_tick=%lld base_rate_hz=%u window_ticks=%lld "
                "config_digest=%016llx topics=%zu\n",
                s.run_id().c_str(), (unsigned long long)s.seed(), (long long)s.end_tick(),
                s.base_rate_hz(), (long long)s.window_ticks(),
                (unsigned long long)s.config_digest(), s.topics().size());
    seen = true;
    for (const auto &t : s.topics())
      writers->insert(t.writer());
    for (const auto &t : s.topics())
      std::printf("topic name=%s type=%s writer=%s period_ticks=%lld writers=%u readers=%u\n",
                  t.topic().c_str(), t.type_name().c_str(), t.writer().c_str(),
                  (long long)t.period_ticks(), t.writers(), t.readers());
  }
  return seen;
}

// Prints only the first grant seen: where the run was when we joined.
void print_grant(fd::DataReader *r, bool *seen) {
  cfsim::Grant s;
  fd::SampleInfo info;
  while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK)
    if (info.valid_data && !*seen) {
      *seen = true;
      std::printf("grant horizon=%lld\n", (long long)s.horizon());
    }
}

void print_states(fd::DataReader *r, long every, long *count) {
  cfsim::State s;
  fd::SampleInfo info;
  while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data || (*count)++ % every != 0) continue;
    std::printf("state vehicle=%u tick=%lld pos_m=%.17g,%.17g,%.17g rpy_deg=%.17g,%.17g,%.17g\n",
                s.vehicle(), (long long)s.tick(), s.pos_m()[0], s.pos_m()[1], s.pos_m()[2],
                s.rpy_deg()[0], s.rpy_deg()[1], s.rpy_deg()[2]);
  }
}

// 0 no end yet, 1 Stop, 2 Abort.
int take_end(fd::DataReader *stop, fd::DataReader *abort) {
  fd::SampleInfo info;
  cfsim::Stop st;
  while (stop->take_next_sample(&st, &info) == ReturnCode_t::RETCODE_OK)
    if (info.valid_data) {
      std::printf("stop tick=%lld reason=%s\n", (long long)st.tick(), st.reason().c_str());
      return 1;
    }
  cfsim::Abort ab;
  while (abort->take_next_sample(&ab, &info) == ReturnCode_t::RETCODE_OK)
    if (info.valid_data) {
      std::printf("abort tick=%lld participant=%s reason=%s\n", (long long)ab.tick(),
                  ab.participant().c_str(), ab.reason().c_str());
      return 2;
    }
  return 0;
}

} // namespace

int main(int argc, char **argv) {
  /* -h, --help and --version, the same in every cfsim program */
  int standard = cfs_version_standard_options(argc, argv, "cfsim-fastdds-observe", usage);
  if (standard >= 0) return standard;
  int domain = 0;
  double timeout_s = 120.0;
  long every = 1;
  static const struct option opts[] = {{"domain", required_argument, 0, 'd'},
                                       {"timeout", required_argument, 0, 't'},
                                       {"every", required_argument, 0, 'e'},
                                       {"help", no_argument, 0, 'h'},
                                       {0, 0, 0, 0}};
  int c;
  char *end = nullptr;
  while ((c = getopt_long(argc, argv, "", opts, nullptr)) != -1) {
    switch (c) {
    case 'd':
      domain = (int)std::strtol(optarg, &end, 10);
      if (*end || domain < 0 || domain > 232) {
        std::fprintf(stderr, "%s: --domain %s: a DDS domain id is 0..232\n", kMe, optarg);
        return 2;
      }
      break;
    case 't':
      timeout_s = std::strtod(optarg, &end);
      if (*end || !(timeout_s > 0)) {
        std::fprintf(stderr, "%s: --timeout %s: seconds > 0\n", kMe, optarg);
        return 2;
      }
      break;
    case 'e':
      every = std::strtol(optarg, &end, 10);
      if (*end || every < 1) {
        std::fprintf(stderr, "%s: --every %s: a count >= 1\n", kMe, optarg);
        return 2;
      }
      break;
    case 'h':
      usage(stdout);
      return 0;
    default:
      usage(stderr);
      return 2;
    }
  }
  if (optind != argc) {
    usage(stderr);
    return 2;
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0); // line by line, for whoever tails it
  fd::DomainParticipant *dp = fdds::create_participant(domain, kMe, nullptr);
  if (!dp) {
    std::fprintf(stderr, "%s: cannot create a Fast DDS participant on domain %d\n", kMe, domain);
    return 1;
  }
  // The observer's readers ask for no liveliness: it only watches.
  const double kLease = 10.0;
  fd::Subscriber *sub = dp->create_subscriber(fd::SUBSCRIBER_QOS_DEFAULT);
  fd::Topic *t_reg = fdds::create_topic(dp, "registration", new cfsim::RegistrationPubSubType());
  fd::Topic *t_start = fdds::create_topic(dp, "start", new cfsim::StartPubSubType());
  fd::Topic *t_grant = fdds::create_topic(dp, "grant", new cfsim::GrantPubSubType());
  fd::Topic *t_stop = fdds::create_topic(dp, "stop", new cfsim::StopPubSubType());
  fd::Topic *t_abort = fdds::create_topic(dp, "abort", new cfsim::AbortPubSubType());
  fd::Topic *t_state = fdds::create_topic(dp, "state", new cfsim::StatePubSubType());
  if (!sub || !t_reg || !t_start || !t_grant || !t_stop || !t_abort || !t_state) {
    std::fprintf(stderr, "%s: cannot create the subscriber and topics\n", kMe);
    return 1;
  }
  fd::DataReaderQos ctl = fdds::control_reader_qos(kLease);
  ctl.liveliness().lease_duration = eprosima::fastrtps::c_TimeInfinite;
  // keep-last 1 is per instance: one registration per participant name
  Readers r = {sub->create_datareader(t_reg, ctl),   sub->create_datareader(t_start, ctl),
               sub->create_datareader(t_grant, ctl), sub->create_datareader(t_stop, ctl),
               sub->create_datareader(t_abort, ctl), nullptr};
  if (!r.registration || !r.start || !r.grant || !r.stop || !r.abort) {
    std::fprintf(stderr, "%s: cannot create the readers\n", kMe);
    return 1;
  }
  std::fprintf(stderr, "%s: watching domain %d\n", kMe, domain);
  double deadline = fdds::now_s() + timeout_s;
  bool grant_seen = false, start_seen = false;
  std::set<std::string> registered, writers;
  long count = 0;
  int ended = 0;
  const eprosima::fastrtps::Duration_t poll(0, 50000000);
  while (!ended && fdds::now_s() < deadline) {
    (r.state ? r.state : r.grant)->wait_for_unread_message(poll);
    print_registrations(r.registration, &registered);
    if (print_start(r.start, &writers)) start_seen = true;
    print_grant(r.grant, &grant_seen);
    // The state reader appears only once the run is granted, i.e. after every participant
    // matched the readers Start told it to expect: an observer is never counted as one of
    // them. It also waits for the registration of every topic's writer, so the run's lineup
    // is printed before its samples. No time limit there but the observer's own: the
    // time-master publishes Start only once every participant registered, and each keeps its
    // registration (transient-local) while it runs, so they all arrive; a participant that
    // dies first ends the run (Abort). A limit of a second let a registration slow to arrive
    // under load come after the first state.
    bool lineup_known = start_seen && std::includes(registered.begin(), registered.end(),
                                                    writers.begin(), writers.end());
    if (grant_seen && lineup_known && !r.state &&
        !(r.state = sub->create_datareader(t_state, fdds::data_reader_qos(false)))) {
      std::fprintf(stderr, "%s: cannot create the state reader\n", kMe);
      return 1;
    }
    if (r.state) print_states(r.state, every, &count);
    ended = take_end(r.stop, r.abort);
  }
  if (r.state) print_states(r.state, every, &count); // what arrived before the end
  dp->delete_contained_entities();
  fd::DomainParticipantFactory::get_instance()->delete_participant(dp);
  if (!ended) {
    std::fprintf(stderr, "%s: no Stop or Abort within %.0f s\n", kMe, timeout_s);
    return 1;
  }
  return ended == 1 ? 0 : 3;
}
