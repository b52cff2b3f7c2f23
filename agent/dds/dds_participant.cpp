#include "agent/dds/dds_participant.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>

#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <filesystem>
#include <mutex>
#include <set>

#include "agent/common/log.hpp"
#include "agent/common/paths.hpp"
#include "agent/dds/contract.hpp"
#include "agent/dds/security.hpp"
#include "agent/dds/shared_memory.hpp"
#include "agent/gate/gate_policy.hpp"

namespace tacc::agent {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

std::string dds_qos_file() {
  if (const char* env = std::getenv("TACC_DDS_QOS"); env && *env) return env;
  return (data_dir() / "dds" / "tacc_qos.xml").string();
}

std::string default_dds_profile_file() {
  if (const char* env = std::getenv("TACC_DDS_PROFILE"); env && *env) return env;
  return (data_dir() / "dds" / "tacc_profiles.xml").string();
}

std::string scenario_digest(const std::string& bytes) { return fnv1a_hex(bytes); }

// The partitions of every writer the participant discovers, recorded before the writer is
// matched (Fast DDS calls on_publisher_discovery before it pairs the writer with a reader), so
// that a sample is never read before its writer's partitions are known.
class DdsParticipant::WriterPartitions : public DomainParticipantListener {
 public:
  void on_publisher_discovery(DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
    const auto guid = info.info.guid();
    std::vector<std::string> names;
    for (auto it = info.info.m_qos.m_partition.begin(); it != info.info.m_qos.m_partition.end();
         ++it)
      names.emplace_back(it->name());
    std::lock_guard<std::mutex> lock(mu_);
    if (info.status == Status::REMOVED_WRITER)
      partitions_.erase(guid);
    else
      partitions_[guid] = std::move(names);
  }
  void onParticipantAuthentication(
      DomainParticipant*, eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    if (info.status ==
        eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::UNAUTHORIZED_PARTICIPANT)
      log::warning("dds", "DDS Security: refused a participant that did not authenticate");
  }
  bool only(const eprosima::fastrtps::rtps::GUID_t& guid, const std::string& partition) const {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = partitions_.find(guid);
    return it != partitions_.end() && it->second.size() == 1 && it->second[0] == partition;
  }

 private:
  mutable std::mutex mu_;
  std::map<eprosima::fastrtps::rtps::GUID_t, std::vector<std::string>> partitions_;
};

namespace {

Status load_profiles(const std::string& path) {
  static std::mutex mu;
  static std::set<std::string> loaded;
  std::lock_guard<std::mutex> lock(mu);
  if (loaded.count(path)) return {};
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return Error::unavailable(
        "DDS profile file " + path +
        " not found (refusing Fast DDS defaults, which multicast on every interface)");
  if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) !=
      ReturnCode_t::RETCODE_OK)
    return Error::unavailable("DDS profile file " + path + " could not be loaded");
  loaded.insert(path);
  return {};
}

// kInvalidArgument unless `address` is one of this host's IPv4 addresses (Fast DDS would find no
// interface to bind and fail without saying why).
Status check_local_address(const std::string& address) {
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return {};  // cannot tell: Fast DDS will
  std::string here;
  bool found = false;
  for (ifaddrs* i = list; i; i = i->ifa_next) {
    if (!i->ifa_addr || i->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(i->ifa_addr)->sin_addr, text, sizeof text);
    found = found || address == text;
    here += std::string(here.empty() ? "" : ", ") + text + " (" + i->ifa_name + ")";
  }
  freeifaddrs(list);
  if (found) return {};
  return Error::invalid_argument("--interface: " + address +
                                 " is not an address of this host (it has " + here + ")");
}

}  // namespace

Result<std::unique_ptr<DdsParticipant>> DdsParticipant::create(const DdsConfig& config,
                                                               const std::string& name) {
  // A DEFAULT_FASTRTPS_PROFILES.xml in the working directory must not change our transports.
  // The environment is changed once per process, at the first participant, before Fast DDS has
  // threads of ours that read it (a process with several participants, as the trainer with
  // --swarms K, would otherwise setenv while earlier participants' threads call getenv).
  static std::once_flag skip_default_xml;
  std::call_once(skip_default_xml, [] { setenv("SKIP_DEFAULT_XML_FILE", "1", 1); });
  const std::string file =
      config.profile_file.empty() ? default_dds_profile_file() : config.profile_file;
  if (auto st = load_profiles(file); !st) return st.error();
  if (auto st = load_profiles(dds_qos_file()); !st) return st.error();
  auto* factory = DomainParticipantFactory::get_instance();
  DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(kParticipantProfile, qos) !=
      ReturnCode_t::RETCODE_OK)
    return Error::unavailable("DDS profile file " + file + " has no participant profile '" +
                              kParticipantProfile + "'");
  qos.name(name);
  auto mode = tacc::agent::discovery_mode(config.profile_file);
  if (!mode) return mode.error();
  std::unique_ptr<DdsParticipant> p(new DdsParticipant());
  p->mode_ = *mode;
  const DiscoveryAddresses& at = config.addresses;
  if (!at.loopback()) {
    if (*mode != DiscoveryMode::kServer)
      return Error::invalid_argument(
          "--interface / --server: need the shipped profile's discovery server (not a --profile "
          "of your own, TACC_DDS_PROFILE or TACC_DDS_DISCOVERY=simple)");
    if (at.interface.empty())
      return Error::invalid_argument("--server: needs --interface (this host's address)");
    if (auto st = check_host_address("--interface", at.interface); !st) return st.error();
    if (config.discovery == DiscoveryRole::kClient) {
      if (at.server.empty())
        return Error::invalid_argument("--interface: needs --server (the channel host's address)");
      if (auto st = check_host_address("--server", at.server); !st) return st.error();
    }
    if (auto st = check_local_address(at.interface); !st) return st.error();
    if (auto st = restrict_transports(at.interface, qos); !st) return st.error();
  }
  // The shipped profile's shared memory: only when asked for, between the processes of one
  // machine (agent/dds/shared_memory.hpp). A profile of the user's keeps its transports.
  auto shm = shared_memory_wanted();
  if (!shm) return shm.error();
  const char* user_profile = std::getenv("TACC_DDS_PROFILE");
  const bool shipped = config.profile_file.empty() && !(user_profile && *user_profile);
  if (shipped && (!*shm || !at.loopback())) drop_shared_memory(qos);
  if (!config.security_dir.empty()) {
    if (auto st = apply_security(config.security_dir, config.identity, qos); !st) return st.error();
    p->secured_ = true;
  }
  if (*mode == DiscoveryMode::kServer) {
    // Fast DDS would add the servers this variable lists (as a server) or become their client
    // (simple discovery): the run's star is all there is.
    static std::once_flag no_ros_servers;
    std::call_once(no_ros_servers, [] { unsetenv("ROS_DISCOVERY_SERVER"); });
    if (p->secured_)
      apply_unicast_star(config.discovery, config.domain, config.timing, qos, at);
    else
      apply_discovery_server(config.discovery, config.domain, config.timing, qos, at);
  }
  p->writer_partitions_ = std::make_unique<WriterPartitions>();
  p->participant_ = factory->create_participant(config.domain, qos, p->writer_partitions_.get(),
                                                StatusMask::none());
  if (!p->participant_) {
    std::string why = "cannot create DDS participant on domain " + std::to_string(config.domain);
    if (*mode == DiscoveryMode::kServer && config.discovery == DiscoveryRole::kServer)
      why += " (as its discovery server on " +
             (at.interface.empty() ? std::string("127.0.0.1") : at.interface) + ":" +
             std::to_string(discovery_server_port(config.domain)) + ": port in use?)";
    if (p->secured_)
      why += " with DDS Security (identity " + config.identity + " in " + config.security_dir +
             ": certificate, key or signed documents refused?)";
    return Error::unavailable(why);
  }
  return p;
}

namespace {

// The publisher or subscriber of `partition` (empty: the default one), made once.
template <typename Entity, typename Qos, typename Create>
Result<Entity*> in_partition(std::map<std::string, Entity*>& made, const std::string& partition,
                             Qos qos, Create create, const char* what) {
  if (auto it = made.find(partition); it != made.end()) return it->second;
  if (!partition.empty()) qos.partition().push_back(partition.c_str());
  Entity* e = create(qos);
  if (!e)
    return Error::unavailable(std::string("cannot create DDS ") + what + " (partition '" +
                              partition + "')");
  made[partition] = e;
  return e;
}

}  // namespace

Result<Publisher*> DdsParticipant::publisher(const std::string& partition) {
  return in_partition(
      publishers_, partition, PUBLISHER_QOS_DEFAULT,
      [this](const PublisherQos& q) { return participant_->create_publisher(q); }, "publisher");
}

Result<Subscriber*> DdsParticipant::subscriber(const std::string& partition) {
  return in_partition(
      subscribers_, partition, SUBSCRIBER_QOS_DEFAULT,
      [this](const SubscriberQos& q) { return participant_->create_subscriber(q); }, "subscriber");
}

bool DdsParticipant::from_node(const InstanceHandle_t& publication, int node) const {
  eprosima::fastrtps::rtps::GUID_t guid;
  eprosima::fastrtps::rtps::iHandle2GUID(guid, publication);
  return writer_partitions_->only(guid, node_partition(node));
}

DdsParticipant::~DdsParticipant() {
  if (!participant_) return;
  if (participant_->delete_contained_entities() != ReturnCode_t::RETCODE_OK)
    log::warning("dds", "DDS delete_contained_entities failed");
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

Result<Topic*> DdsParticipant::topic(const std::string& name, TypeSupport type) {
  if (!participant_->find_type(type.get_type_name())) {
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK)
      return Error::unavailable("cannot register DDS type " + type.get_type_name());
  }
  Topic* t = participant_->create_topic(name, type.get_type_name(), TOPIC_QOS_DEFAULT);
  if (!t) return Error::unavailable("cannot create DDS topic " + name);
  return t;
}

Result<DataWriter*> DdsParticipant::writer(Topic* topic, const std::string& profile,
                                           const std::string& partition) {
  auto pub = publisher(partition);
  if (!pub) return pub.error();
  DataWriter* w = (*pub)->create_datawriter_with_profile(topic, profile);
  if (!w)
    return Error::unavailable("cannot create DDS writer with profile " + profile + " on " +
                              topic->get_name() +
                              (partition.empty() ? "" : " in partition " + partition) +
                              (secured_ ? " (not permitted to this identity?)" : ""));
  return w;
}

Result<DataReader*> DdsParticipant::reader(Topic* topic, const std::string& profile,
                                           const std::string& partition) {
  auto sub = subscriber(partition);
  if (!sub) return sub.error();
  DataReader* r = (*sub)->create_datareader_with_profile(topic, profile);
  if (!r)
    return Error::unavailable("cannot create DDS reader with profile " + profile + " on " +
                              topic->get_name() +
                              (partition.empty() ? "" : " in partition " + partition) +
                              (secured_ ? " (not permitted to this identity?)" : ""));
  return r;
}

}  // namespace tacc::agent
