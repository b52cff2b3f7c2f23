// The project's one door to Fast DDS: a participant created from the XML profiles file (the
// loopback-only launch/dds/tacc_profiles.xml unless the user passes another), with RAII for
// everything it creates. Used by tacc_agent and by the channel emulator's DDS host.
#pragma once

#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <memory>
#include <string>

#include "agent/common/status.hpp"
#include "agent/dds/discovery.hpp"

namespace tacc::agent {

struct DdsConfig {
  int domain = 0;            // each run gets its own (tacc_launch picks a free one)
  std::string profile_file;  // empty: default_dds_profile_file()
  // With the shipped profile (agent/dds/discovery.hpp): the run's discovery server (the channel)
  // or one of its clients (everyone else). A profile of the user's decides for itself.
  DiscoveryRole discovery = DiscoveryRole::kClient;
  DiscoveryTiming timing;
  // Multi-host runs: the star on the swarm network's addresses (empty: 127.0.0.1).
  DiscoveryAddresses addresses;
  // DDS Security (agent/dds/security.hpp): the run's security directory and this participant's
  // identity in it (channel_identity(), node_identity(j)); an empty directory: none.
  std::string security_dir;
  std::string identity;
};

// $TACC_DDS_PROFILE if set, else dds/tacc_profiles.xml in data_dir() (agent/common/paths.hpp):
// build/share/tacc in the build tree (a copy of launch/dds), <prefix>/share/tacc when installed.
std::string default_dds_profile_file();

// Digest of a resolved scenario (FNV-1a 64 of its serialisation, hex): agents and channel check
// that they run the same episode.
std::string scenario_digest(const std::string& serialized_resolved_scenario);

class DdsParticipant {
 public:
  // Refuses to start (with the reason) if the profile file is missing or invalid: falling back
  // to Fast DDS's defaults would send discovery traffic out of every interface. Every failure is
  // kUnavailable (the tools report a DDS that cannot be set up as a failure of the run, exit 1),
  // but a bad TACC_DDS_DISCOVERY (kInvalidArgument). A discovery server whose port is taken
  // fails here, naming the port. Addresses (config.addresses) need the shipped profile's star
  // (kInvalidArgument with a profile of the user's or TACC_DDS_DISCOVERY=simple, or a bad address).
  static Result<std::unique_ptr<DdsParticipant>> create(const DdsConfig& config,
                                                        const std::string& name);
  ~DdsParticipant();
  DdsParticipant(const DdsParticipant&) = delete;
  DdsParticipant& operator=(const DdsParticipant&) = delete;

  // Registers the type (once) and creates the topic.
  Result<eprosima::fastdds::dds::Topic*> topic(const std::string& name,
                                               eprosima::fastdds::dds::TypeSupport type);
  // How this participant discovers the others.
  DiscoveryMode discovery_mode() const { return mode_; }
  // `profile`: an endpoint profile of tacc_qos.xml (the k...Profile names of
  // agent/dds/contract.hpp).
  // `partition`: the publisher's or subscriber's partition (agent/dds/contract.hpp's
  // node_partition(j) for node j's samples on a shared topic, node_partitions() to read them all);
  // empty: the default partition.
  Result<eprosima::fastdds::dds::DataWriter*> writer(eprosima::fastdds::dds::Topic* topic,
                                                     const std::string& profile,
                                                     const std::string& partition = "");
  Result<eprosima::fastdds::dds::DataReader*> reader(eprosima::fastdds::dds::Topic* topic,
                                                     const std::string& profile,
                                                     const std::string& partition = "");
  // Whether the sample (SampleInfo::publication_handle) came from a writer of node `node`: one
  // discovered in node_partition(node) and no other partition. With DDS Security only node j's
  // identity may publish there, so a node's samples cannot come from anyone else; without it,
  // only what the writer declared is checked.
  bool from_node(const eprosima::fastdds::dds::InstanceHandle_t& publication, int node) const;

 private:
  DdsParticipant() = default;
  Result<eprosima::fastdds::dds::Publisher*> publisher(const std::string& partition);
  Result<eprosima::fastdds::dds::Subscriber*> subscriber(const std::string& partition);
  DiscoveryMode mode_ = DiscoveryMode::kProfile;
  bool secured_ = false;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Publisher*> publishers_;    // by partition
  std::map<std::string, eprosima::fastdds::dds::Subscriber*> subscribers_;  // by partition
  class WriterPartitions;  // the partitions of every writer discovered, by its GUID
  std::unique_ptr<WriterPartitions> writer_partitions_;
};

}  // namespace tacc::agent
