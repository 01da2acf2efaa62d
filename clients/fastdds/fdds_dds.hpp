// fdds_dds: what every Fast DDS client of a cfsim run shares: a loopback-only participant and
// the QoS of qos/cfs_qos.c, spelled in Fast DDS terms (README: external DDS clients).
#ifndef FDDS_DDS_HPP
#define FDDS_DDS_HPP

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <string>

namespace fdds {

namespace fd = eprosima::fastdds::dds;

// A participant on the given domain that talks over UDP on 127.0.0.1 only (no shared memory,
// which Cyclone does not speak), with 127.0.0.1 as its initial peer for every participant index
// Cyclone may take (qos/loopback.xml.in: MaxAutoParticipantIndex 120). NULL on failure.
fd::DomainParticipant *create_participant(int domain, const std::string &name,
                                          fd::DomainParticipantListener *listener);

// Registers the type (cfsim::X, the IDL's module and name) and creates topic cfsim_<topic>.
fd::Topic *create_topic(fd::DomainParticipant *dp, const std::string &topic,
                        fd::TopicDataType *type);

// cfs_qos_control: reliable, keep-last 1, transient-local, automatic liveliness with lease_s.
fd::DataWriterQos control_writer_qos(double lease_s);
fd::DataReaderQos control_reader_qos(double lease_s);
// cfs_qos_data: reliable, keep-all, volatile; a writer carries its participant's name as user
// data, which the Cyclone readers check against the topic's owner.
fd::DataWriterQos data_writer_qos(double lease_s, const std::string &owner);
// reliable: a lockstep consumer; otherwise best effort, for observers that must never hold
// back the run's writers. participant: the consumer's name as user data (the run's writers
// count only named readers as theirs); empty for an observer.
fd::DataReaderQos data_reader_qos(bool reliable, const std::string &participant = "");

// Seconds of a monotonic clock.
double now_s();

} // namespace fdds

#endif
