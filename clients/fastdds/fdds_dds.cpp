#include "fdds_dds.hpp"

#include <chrono>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <memory>

namespace fdds {

using eprosima::fastrtps::Duration_t;

// Cyclone probes participant indices 0..120 (qos/loopback.xml.in); so do we.
static const uint32_t kMaxParticipantIndex = 120;

fd::DomainParticipant *create_participant(int domain, const std::string &name,
                                          fd::DomainParticipantListener *listener) {
  fd::DomainParticipantQos q;
  q.name(name);
  q.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  udp->maxInitialPeersRange = kMaxParticipantIndex + 1;
  q.transport().user_transports.push_back(udp);
  eprosima::fastrtps::rtps::Locator_t peer;
  peer.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
  q.wire_protocol().builtin.initialPeersList.push_back(peer);
  // discovery callbacks reach the listener whatever the mask; statuses stay with the entities
  return fd::DomainParticipantFactory::get_instance()->create_participant(domain, q, listener,
                                                                          fd::StatusMask::none());
}

fd::Topic *create_topic(fd::DomainParticipant *dp, const std::string &topic,
                        fd::TopicDataType *type) {
  fd::TypeSupport ts(type);
  if (ts.register_type(dp) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) return nullptr;
  return dp->create_topic("cfsim_" + topic, ts.get_type_name(), fd::TOPIC_QOS_DEFAULT);
}

static void liveliness(fd::LivelinessQosPolicy &l, double lease_s) {
  l.kind = fd::AUTOMATIC_LIVELINESS_QOS;
  l.lease_duration = Duration_t(lease_s);
  l.announcement_period = Duration_t(lease_s / 4.0); // must be shorter than the lease
}

fd::DataWriterQos control_writer_qos(double lease_s) {
  fd::DataWriterQos q = fd::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = fd::RELIABLE_RELIABILITY_QOS;
  q.reliability().max_blocking_time = Duration_t(10, 0);
  q.history().kind = fd::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  q.durability().kind = fd::TRANSIENT_LOCAL_DURABILITY_QOS;
  liveliness(q.liveliness(), lease_s);
  return q;
}

fd::DataReaderQos control_reader_qos(double lease_s) {
  fd::DataReaderQos q = fd::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = fd::RELIABLE_RELIABILITY_QOS;
  q.history().kind = fd::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  q.durability().kind = fd::TRANSIENT_LOCAL_DURABILITY_QOS;
  liveliness(q.liveliness(), lease_s);
  return q;
}

fd::DataWriterQos data_writer_qos(double lease_s, const std::string &owner) {
  fd::DataWriterQos q = fd::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = fd::RELIABLE_RELIABILITY_QOS;
  q.reliability().max_blocking_time = Duration_t(10, 0);
  q.history().kind = fd::KEEP_ALL_HISTORY_QOS;
  q.durability().kind = fd::VOLATILE_DURABILITY_QOS;
  liveliness(q.liveliness(), lease_s);
  q.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(owner.begin(), owner.end()));
  return q;
}

fd::DataReaderQos data_reader_qos(bool reliable, const std::string &participant) {
  fd::DataReaderQos q = fd::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = reliable ? fd::RELIABLE_RELIABILITY_QOS : fd::BEST_EFFORT_RELIABILITY_QOS;
  q.history().kind = fd::KEEP_ALL_HISTORY_QOS;
  q.durability().kind = fd::VOLATILE_DURABILITY_QOS;
  if (!participant.empty())
    q.user_data().data_vec(
        std::vector<eprosima::fastrtps::rtps::octet>(participant.begin(), participant.end()));
  return q;
}

double now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

} // namespace fdds
