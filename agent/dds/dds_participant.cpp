#include "agent/dds/dds_participant.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>

#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <filesystem>
#include <mutex>
#include <set>

#include "agent/common/log.hpp"
#include "agent/common/paths.hpp"
#include "agent/dds/contract.hpp"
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
  setenv("SKIP_DEFAULT_XML_FILE", "1", 1);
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
  if (*mode == DiscoveryMode::kServer) {
    // Fast DDS would add the servers this variable lists (as a server) or become their client
    // (simple discovery): the run's star is all there is.
    unsetenv("ROS_DISCOVERY_SERVER");
    apply_discovery_server(config.discovery, config.domain, config.timing, qos, at);
  }
  p->participant_ = factory->create_participant(config.domain, qos);
  if (!p->participant_) {
    std::string why = "cannot create DDS participant on domain " + std::to_string(config.domain);
    if (*mode == DiscoveryMode::kServer && config.discovery == DiscoveryRole::kServer)
      why += " (as its discovery server on " +
             (at.interface.empty() ? std::string("127.0.0.1") : at.interface) + ":" +
             std::to_string(discovery_server_port(config.domain)) + ": port in use?)";
    return Error::unavailable(why);
  }
  p->publisher_ = p->participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  p->subscriber_ = p->participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (!p->publisher_ || !p->subscriber_)
    return Error::unavailable("cannot create DDS publisher/subscriber");
  return p;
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

Result<DataWriter*> DdsParticipant::writer(Topic* topic, const std::string& profile) {
  DataWriter* w = publisher_->create_datawriter_with_profile(topic, profile);
  if (!w)
    return Error::unavailable("cannot create DDS writer with profile " + profile + " on " +
                              topic->get_name());
  return w;
}

Result<DataReader*> DdsParticipant::reader(Topic* topic, const std::string& profile) {
  DataReader* r = subscriber_->create_datareader_with_profile(topic, profile);
  if (!r)
    return Error::unavailable("cannot create DDS reader with profile " + profile + " on " +
                              topic->get_name());
  return r;
}

}  // namespace tacc::agent
