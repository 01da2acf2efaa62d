// cfsim-fastdds-trajectory: the trajectory client's role in a cfsim run, on Fast DDS. It does
// what services/runtime/cfs_node.c and cfs_exec.c do for cfsim-trajectory, over the wire only:
//   register (name, role, vehicles, rate, reads state, writes setpoint, IDL hash) -> Start
//   (config digest checked, periods) -> every endpoint matched -> Progress -1 (ready)
//   -> per step at tick t <= the granted horizon: the state stamped floor(t/P)*P of each
//   vehicle, the trajectory service's own step (fdds_role), set points stamped t
//   -> Progress after the end tick -> Stop (exit 0) or Abort (exit 3).
// Start it in place of cfsim-trajectory: cfsim-launch SCENARIO --external trajectory.
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <getopt.h>
#include <mutex>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

#include "cfsimPubSubTypes.h"
#include "fdds_dds.hpp"
#include "fdds_role.h"
#include "cfs_version.h"

namespace fd = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

enum { kExitOk = 0, kExitError = 1, kExitUsage = 2, kExitAborted = 3 };

// A participant blocked this long on an input reports its exact progress (cfs_node.h).
const double kBlockedReportS = 0.3;
const Duration_t kPoll(0, 100000000);

// Writers of the state topic as discovery saw them, with their user data (the owner's name).
class Discovery : public fd::DomainParticipantListener {
public:
  void on_publisher_discovery(fd::DomainParticipant *,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo &&info) override {
    if (info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER ||
        info.info.topicName().to_string() != "cfsim_state")
      return;
    const auto &ud = info.info.m_qos.m_userData.data_vec();
    InstanceHandle_t h;
    h = info.info.guid();
    std::lock_guard<std::mutex> lock(mu_);
    writers_.emplace_back(h, std::string(ud.begin(), ud.end()));
  }
  // The publications of `owner` known now; later ones are never the owner (as cfs_node).
  std::vector<InstanceHandle_t> owned_by(const std::string &owner) {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<InstanceHandle_t> out;
    for (const auto &w : writers_)
      if (w.second == owner) out.push_back(w.first);
    return out;
  }

private:
  std::mutex mu_;
  std::vector<std::pair<InstanceHandle_t, std::string>> writers_;
};

struct TopicInfo {
  std::string writer;
  int64_t period_ticks = 0;
  uint32_t writers = 0, readers = 0;
  bool found = false;
};

class Client {
public:
  Client(fdds_role *role, const fdds_role_info &info) : role_(role), info_(info) {}
  ~Client();
  int run(int domain);
  const std::string &error() const { return err_; }
  bool aborted() const { return aborted_; }

private:
  bool fail(const char *fmt, ...) __attribute__((format(printf, 2, 3)));
  bool create_entities(int domain);
  bool publish_registration();
  bool await_start();
  bool await_matched();
  void drain_control();
  bool drain_state();
  int await_grant(int64_t tick);
  bool read_state(uint32_t vehicle, int64_t stamp, fdds_state *out);
  bool publish_progress(int64_t tick);
  bool check_run();

  fdds_role *role_;
  fdds_role_info info_;
  std::string err_;
  Discovery discovery_;
  fd::DomainParticipant *dp_ = nullptr;
  fd::Publisher *pub_ = nullptr;
  fd::Subscriber *sub_ = nullptr;
  fd::DataWriter *w_reg_ = nullptr, *w_prog_ = nullptr, *w_sp_ = nullptr;
  fd::DataReader *r_start_ = nullptr, *r_grant_ = nullptr, *r_stop_ = nullptr, *r_abort_ = nullptr,
                 *r_state_ = nullptr;
  // from Start
  int64_t end_tick_ = 0, window_ticks_ = 0, period_ = 0;
  uint32_t base_rate_hz_ = 0;
  TopicInfo state_, setpoint_;
  std::vector<InstanceHandle_t> owners_;
  // lockstep state
  int64_t horizon_ = -1, reported_ = -2, report_every_ = 1, stepping_ = 0;
  bool master_alive_ = false, stopped_ = false, aborted_ = false;
  std::vector<std::deque<cfsim::State>> rings_; // per vehicle, in stamp order
  uint64_t refused_ = 0;
};

bool Client::fail(const char *fmt, ...) {
  char buf[1024];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  err_ = buf;
  return false;
}

Client::~Client() {
  if (refused_)
    std::fprintf(stderr, "cfsim-fastdds-trajectory (%s): refused %llu state samples\n", info_.name,
                 (unsigned long long)refused_);
  if (dp_) {
    dp_->delete_contained_entities();
    fd::DomainParticipantFactory::get_instance()->delete_participant(dp_);
  }
}

bool Client::create_entities(int domain) {
  dp_ = fdds::create_participant(domain, std::string("cfsim-fastdds-trajectory ") + info_.name,
                                 &discovery_);
  if (!dp_) return fail("cannot create a Fast DDS participant on domain %d", domain);
  pub_ = dp_->create_publisher(fd::PUBLISHER_QOS_DEFAULT);
  sub_ = dp_->create_subscriber(fd::SUBSCRIBER_QOS_DEFAULT);
  fd::Topic *t_reg = fdds::create_topic(dp_, "registration", new cfsim::RegistrationPubSubType());
  fd::Topic *t_prog = fdds::create_topic(dp_, "progress", new cfsim::ProgressPubSubType());
  fd::Topic *t_start = fdds::create_topic(dp_, "start", new cfsim::StartPubSubType());
  fd::Topic *t_grant = fdds::create_topic(dp_, "grant", new cfsim::GrantPubSubType());
  fd::Topic *t_stop = fdds::create_topic(dp_, "stop", new cfsim::StopPubSubType());
  fd::Topic *t_abort = fdds::create_topic(dp_, "abort", new cfsim::AbortPubSubType());
  fd::Topic *t_state = fdds::create_topic(dp_, "state", new cfsim::StatePubSubType());
  fd::Topic *t_sp = fdds::create_topic(dp_, "setpoint", new cfsim::SetpointPubSubType());
  if (!pub_ || !sub_ || !t_reg || !t_prog || !t_start || !t_grant || !t_stop || !t_abort ||
      !t_state || !t_sp)
    return fail("cannot create the publisher, subscriber and topics");
  const fd::DataWriterQos wctl = fdds::control_writer_qos(info_.lease_s);
  const fd::DataReaderQos rctl = fdds::control_reader_qos(info_.lease_s);
  w_reg_ = pub_->create_datawriter(t_reg, wctl);
  w_prog_ = pub_->create_datawriter(t_prog, wctl);
  w_sp_ = pub_->create_datawriter(t_sp, fdds::data_writer_qos(info_.lease_s, info_.name));
  r_start_ = sub_->create_datareader(t_start, rctl);
  r_grant_ = sub_->create_datareader(t_grant, rctl);
  r_stop_ = sub_->create_datareader(t_stop, rctl);
  r_abort_ = sub_->create_datareader(t_abort, rctl);
  r_state_ = sub_->create_datareader(t_state, fdds::data_reader_qos(true, info_.name));
  if (!w_reg_ || !w_prog_ || !w_sp_ || !r_start_ || !r_grant_ || !r_stop_ || !r_abort_ || !r_state_)
    return fail("cannot create the readers and writers");
  rings_.resize((size_t)info_.n_vehicles);
  return true;
}

bool Client::publish_registration() {
  cfsim::Registration r;
  r.name(info_.name);
  r.role(info_.role);
  std::vector<uint32_t> vehicles;
  for (int v = 0; v < info_.n_vehicles && v < 256; v++)
    vehicles.push_back((uint32_t)v);
  r.vehicles(vehicles);
  r.rates_hz({info_.rate_hz});
  r.reads({"state"});
  cfsim::PortDecl w;
  w.topic("setpoint");
  w.type_name("Setpoint");
  w.rate_hz(info_.rate_hz);
  w.offset_periods(0);
  r.writes({w});
  r.type_hash(info_.type_hash);
  r.build_version(info_.build_version);
  r.pid((int32_t)getpid());
  return w_reg_->write(&r) || fail("publish registration failed");
}

bool Client::await_start() {
  const double limit = info_.start_timeout_s + 5.0, deadline = fdds::now_s() + limit;
  cfsim::Start st;
  fd::SampleInfo si;
  for (;;) {
    if (r_start_->take_next_sample(&st, &si) == ReturnCode_t::RETCODE_OK && si.valid_data) break;
    drain_control();
    if (aborted_) return false;
    if (fdds::now_s() > deadline) return fail("no Start from the time-master within %.1f s", limit);
    r_start_->wait_for_unread_message(kPoll);
  }
  if (st.config_digest() != info_.config_digest)
    return fail("scenario differs from the time-master's (digest %016llx, master %016llx): start "
                "every participant with the same scenario and --set",
                (unsigned long long)info_.config_digest, (unsigned long long)st.config_digest());
  end_tick_ = st.end_tick();
  window_ticks_ = st.window_ticks();
  base_rate_hz_ = st.base_rate_hz();
  if (info_.rate_hz == 0 || base_rate_hz_ % info_.rate_hz != 0)
    return fail("task rate %u Hz does not divide the base rate %u Hz", info_.rate_hz,
                base_rate_hz_);
  period_ = base_rate_hz_ / info_.rate_hz;
  for (const auto &t : st.topics()) {
    TopicInfo *ti = t.topic() == "state" ? &state_ : t.topic() == "setpoint" ? &setpoint_ : nullptr;
    if (!ti) continue;
    ti->writer = t.writer();
    ti->period_ticks = t.period_ticks();
    ti->writers = t.writers();
    ti->readers = t.readers();
    ti->found = true;
  }
  if (!state_.found || state_.period_ticks <= 0)
    return fail("input topic 'state' has no writer in this run");
  report_every_ = window_ticks_ / 2 > 1 ? window_ticks_ / 2 : 1;
  return true;
}

// Every endpoint matched as Start says; a QoS mismatch is named, not waited out.
bool Client::await_matched() {
  const double deadline = fdds::now_s() + info_.start_timeout_s;
  for (;;) {
    fd::SubscriptionMatchedStatus sm;
    fd::PublicationMatchedStatus pm;
    r_state_->get_subscription_matched_status(sm);
    w_sp_->get_publication_matched_status(pm);
    if ((uint32_t)sm.current_count >= state_.writers &&
        (uint32_t)pm.current_count >= setpoint_.readers)
      break;
    fd::RequestedIncompatibleQosStatus rq;
    fd::OfferedIncompatibleQosStatus oq;
    r_state_->get_requested_incompatible_qos_status(rq);
    w_sp_->get_offered_incompatible_qos_status(oq);
    if (rq.total_count)
      return fail("topic 'state': a writer offers incompatible QoS (policy id %u)",
                  (unsigned)rq.last_policy_id);
    if (oq.total_count)
      return fail("topic 'setpoint': a reader requests incompatible QoS (policy id %u)",
                  (unsigned)oq.last_policy_id);
    drain_control();
    if (aborted_) return false;
    if (fdds::now_s() > deadline)
      return fail("state: %d of %u writers, setpoint: %d of %u readers matched after %.1f s (a "
                  "type or QoS mismatch, or a participant that is gone)",
                  sm.current_count, state_.writers, pm.current_count, setpoint_.readers,
                  info_.start_timeout_s);
    usleep(5000);
  }
  owners_ = discovery_.owned_by(state_.writer);
  if (owners_.empty())
    return fail("topic 'state': none of its writers belongs to '%s', its owner",
                state_.writer.c_str());
  return publish_progress(-1);
}

void Client::drain_control() {
  fd::SampleInfo si;
  cfsim::Grant g;
  while (r_grant_->take_next_sample(&g, &si) == ReturnCode_t::RETCODE_OK)
    if (si.valid_data && g.horizon() > horizon_) horizon_ = g.horizon();
  cfsim::Stop st;
  while (r_stop_->take_next_sample(&st, &si) == ReturnCode_t::RETCODE_OK)
    if (si.valid_data && !aborted_) {
      stopped_ = true;
      err_ = st.reason();
    }
  cfsim::Abort ab;
  while (r_abort_->take_next_sample(&ab, &si) == ReturnCode_t::RETCODE_OK)
    if (si.valid_data) {
      aborted_ = true;
      fail("run aborted at tick %lld: %s%s%s", (long long)ab.tick(), ab.participant().c_str(),
           ab.participant().empty() ? "" : ": ", ab.reason().c_str());
    }
  fd::LivelinessChangedStatus lc;
  if (r_grant_->get_liveliness_changed_status(lc) == ReturnCode_t::RETCODE_OK) {
    if (lc.alive_count > 0)
      master_alive_ = true;
    else if (master_alive_ && !stopped_ && !aborted_) {
      aborted_ = true;
      fail("lost the time-master (liveliness)");
    }
  }
}

// Keep the owner's valid samples, per vehicle in stamp order; refuse the rest (as cfs_node).
bool Client::drain_state() {
  cfsim::State s;
  fd::SampleInfo si;
  while (r_state_->take_next_sample(&s, &si) == ReturnCode_t::RETCODE_OK) {
    if (!si.valid_data) continue;
    bool owned = false;
    for (const auto &h : owners_)
      owned = owned || h == si.publication_handle;
    bool finite = true;
    for (double x : s.pos_m())
      finite = finite && std::isfinite(x);
    const uint32_t v = s.vehicle();
    if (!owned || (int)v >= info_.n_vehicles || s.tick() < 0 ||
        s.tick() % state_.period_ticks != 0 ||
        (!rings_[v].empty() && rings_[v].back().tick() >= s.tick())) {
      refused_++;
      continue;
    }
    if (!finite)
      return fail("invalid input: a 'state' sample with a non-finite position (vehicle "
                  "%u, tick %lld)",
                  v, (long long)s.tick());
    rings_[v].push_back(s);
  }
  return true;
}

bool Client::publish_progress(int64_t tick) {
  cfsim::Progress p;
  p.name(info_.name);
  p.tick(tick);
  if (!w_prog_->write(&p)) return fail("publish progress failed");
  reported_ = tick;
  return true;
}

bool Client::check_run() {
  return !aborted_;
}

// 0: tick may run, 1: the run stopped, -1: error.
int Client::await_grant(int64_t tick) {
  if (tick <= horizon_) return 0;
  drain_control();
  const double deadline = fdds::now_s() + info_.wait_timeout_s;
  while (tick > horizon_) {
    if (!check_run()) return -1;
    if (stopped_) return 1;
    if (reported_ < tick - 1 && !publish_progress(tick - 1)) return -1;
    if (fdds::now_s() > deadline) {
      fail("no grant for tick %lld from the time-master within %.1f s", (long long)tick,
           info_.wait_timeout_s);
      return -1;
    }
    r_grant_->wait_for_unread_message(kPoll);
    drain_control();
  }
  return check_run() ? 0 : -1;
}

bool Client::read_state(uint32_t vehicle, int64_t stamp, fdds_state *out) {
  std::deque<cfsim::State> &ring = rings_[vehicle];
  const double t0 = fdds::now_s();
  for (;;) {
    while (!ring.empty() && ring.front().tick() < stamp)
      ring.pop_front();
    if (!ring.empty()) {
      const cfsim::State &s = ring.front();
      if (s.tick() != stamp)
        return fail("topic 'state' vehicle %u: no sample stamped %lld (next is %lld)", vehicle,
                    (long long)stamp, (long long)s.tick());
      std::memcpy(out->pos_m, s.pos_m().data(), sizeof out->pos_m);
      std::memcpy(out->quat_xyzw, s.quat_xyzw().data(), sizeof out->quat_xyzw);
      std::memcpy(out->rpy_deg, s.rpy_deg().data(), sizeof out->rpy_deg);
      std::memcpy(out->vel_ms, s.vel_ms().data(), sizeof out->vel_ms);
      std::memcpy(out->omega_rads, s.omega_rads().data(), sizeof out->omega_rads);
      return true;
    }
    if (!check_run()) return false;
    const double waited = fdds::now_s() - t0;
    // waiting long: say exactly how far we are, so the time-master blames the one stuck
    if (waited > kBlockedReportS && reported_ < stepping_ - 1 && !publish_progress(stepping_ - 1))
      return false;
    if (waited > info_.wait_timeout_s)
      return fail("topic 'state' vehicle %u: sample stamped %lld did not arrive within %.1f s",
                  vehicle, (long long)stamp, info_.wait_timeout_s);
    r_state_->wait_for_unread_message(kPoll);
    drain_control();
    if (!drain_state()) return false;
  }
}

int Client::run(int domain) {
  if (!create_entities(domain) || !publish_registration() || !await_start() || !await_matched())
    return aborted_ ? kExitAborted : kExitError;
  std::vector<fdds_state> in((size_t)info_.n_vehicles);
  std::vector<fdds_setpoint> out((size_t)info_.n_vehicles);
  char err[1024];
  for (int64_t tick = 0; tick <= end_tick_; tick += period_) {
    int g = await_grant(tick);
    if (g == 1) return kExitOk; // stopped early (the master ends the run)
    if (g < 0) return aborted_ ? kExitAborted : kExitError;
    stepping_ = tick;
    const int64_t stamp = fdds_expected_stamp(tick, state_.period_ticks);
    if (!drain_state()) return kExitError;
    for (int v = 0; v < info_.n_vehicles; v++)
      if (!read_state((uint32_t)v, stamp, &in[(size_t)v]))
        return aborted_ ? kExitAborted : kExitError;
    if (fdds_role_step(role_, tick, period_, in.data(), out.data(), err, sizeof err) != 0)
      return fail("%s", err), kExitError;
    for (int v = 0; v < info_.n_vehicles; v++) {
      const fdds_setpoint &o = out[(size_t)v];
      cfsim::Setpoint sp;
      sp.vehicle((uint32_t)v);
      sp.tick(tick);
      sp.rpy_deg({o.rpy_deg[0], o.rpy_deg[1], o.rpy_deg[2]});
      sp.thrust_pwm(o.thrust_pwm);
      sp.target_pos_m({o.target_pos_m[0], o.target_pos_m[1], o.target_pos_m[2]});
      if (!w_sp_->write(&sp)) return fail("topic 'setpoint': write failed"), kExitError;
    }
    if (tick - reported_ >= report_every_ && !publish_progress(tick)) return kExitError;
  }
  // every tick done: report the end and wait for Stop
  int g = await_grant(end_tick_ + 1);
  if (g == 1) return kExitOk;
  if (g == 0) return fail("time-master granted beyond the end tick"), kExitError;
  return aborted_ ? kExitAborted : kExitError;
}

void usage(FILE *out) {
  std::fprintf(out, "usage: cfsim-fastdds-trajectory --scenario NAME|FILE [--set key=value]... "
                    "[--name NAME] [--domain N]\n"
                    "  Takes the trajectory client's role in a cfsim run over Fast DDS (UDP on "
                    "127.0.0.1, DDS domain N, default 0).\n"
                    "  Start the run with cfsim-launch SCENARIO --external trajectory, then this "
                    "with --scenario RUNDIR/scenario.yaml.\n");
}

} // namespace

int main(int argc, char **argv) {
  /* -h, --help and --version, the same in every cfsim program */
  int standard = cfs_version_standard_options(argc, argv, "cfsim-fastdds-trajectory", usage);
  if (standard >= 0) return standard;
  const char *scenario = nullptr, *name = nullptr;
  std::vector<const char *> sets;
  int domain = 0;
  static const struct option opts[] = {
      {"scenario", required_argument, 0, 's'}, {"set", required_argument, 0, 'S'},
      {"name", required_argument, 0, 'n'},     {"domain", required_argument, 0, 'd'},
      {"help", no_argument, 0, 'h'},           {0, 0, 0, 0}};
  int c;
  char *end = nullptr;
  while ((c = getopt_long(argc, argv, "", opts, nullptr)) != -1) {
    switch (c) {
    case 's':
      scenario = optarg;
      break;
    case 'S':
      if (sets.size() == 64) {
        std::fprintf(stderr, "cfsim-fastdds-trajectory: too many --set options\n");
        return kExitUsage;
      }
      sets.push_back(optarg);
      break;
    case 'n':
      name = optarg;
      break;
    case 'd':
      domain = (int)std::strtol(optarg, &end, 10);
      if (*end || domain < 0 || domain > 232) {
        std::fprintf(stderr, "cfsim-fastdds-trajectory: --domain %s: a DDS domain id is 0..232\n",
                     optarg);
        return kExitUsage;
      }
      break;
    case 'h':
      usage(stdout);
      return kExitOk;
    default:
      usage(stderr);
      return kExitUsage;
    }
  }
  if (!scenario || optind != argc) {
    usage(stderr);
    return kExitUsage;
  }
  char err[1024];
  fdds_role_info info;
  fdds_role *role =
      fdds_trajectory_create(scenario, sets.data(), (int)sets.size(), name, &info, err, sizeof err);
  if (!role) {
    std::fprintf(stderr, "cfsim-fastdds-trajectory: %s\n", err);
    return kExitUsage;
  }
  int rc;
  {
    Client client(role, info);
    rc = client.run(domain);
    if (rc != kExitOk)
      std::fprintf(stderr, "cfsim-fastdds-trajectory (%s): %s\n", info.name,
                   client.error().c_str());
  }
  fdds_role_destroy(role);
  return rc;
}
