#include "agent/dds/discovery.hpp"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastrtps/utils/IPLocator.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace tacc::agent {

namespace {

using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
using eprosima::fastrtps::rtps::GuidPrefix_t;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;
using eprosima::fastrtps::rtps::RemoteServerAttributes;

Duration_t duration(double s) {
  const double whole = std::floor(s);
  return Duration_t(static_cast<int32_t>(whole), static_cast<uint32_t>((s - whole) * 1e9));
}

Locator_t server_locator(int domain) {
  Locator_t loc;
  IPLocator::setIPv4(loc, 127, 0, 0, 1);
  loc.port = static_cast<uint32_t>(discovery_server_port(domain));
  return loc;
}

}  // namespace

int discovery_server_port(int domain) { return kDiscoveryServerPortBase + domain; }

Result<DiscoveryMode> discovery_mode(const std::string& profile_file) {
  std::string mode = "server";
  if (const char* env = std::getenv("TACC_DDS_DISCOVERY"); env && *env) mode = env;
  if (mode != "server" && mode != "simple")
    return Error::invalid_argument("TACC_DDS_DISCOVERY: must be server or simple, got '" + mode +
                                   "'");
  const char* user_profile = std::getenv("TACC_DDS_PROFILE");
  const bool shipped = profile_file.empty() && !(user_profile && *user_profile);
  return shipped && mode == "server" ? DiscoveryMode::kServer : DiscoveryMode::kProfile;
}

void apply_discovery_server(DiscoveryRole role, int domain, const DiscoveryTiming& timing,
                            eprosima::fastdds::dds::DomainParticipantQos& qos) {
  auto& config = qos.wire_protocol().builtin.discovery_config;
  GuidPrefix_t prefix;
  eprosima::fastdds::rtps::get_server_client_default_guidPrefix(domain, prefix);
  if (role == DiscoveryRole::kServer) {
    config.discoveryProtocol = DiscoveryProtocol_t::SERVER;
    qos.wire_protocol().prefix = prefix;
    qos.wire_protocol().builtin.metatrafficUnicastLocatorList.clear();
    qos.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(server_locator(domain));
  } else {
    config.discoveryProtocol = DiscoveryProtocol_t::CLIENT;
    RemoteServerAttributes server;
    server.guidPrefix = prefix;
    server.metatrafficUnicastLocatorList.push_back(server_locator(domain));
    config.m_DiscoveryServers.clear();
    config.m_DiscoveryServers.push_back(server);
    // A listening locator of its own (port 0: the one Fast DDS computes for the participant), so
    // that Fast DDS adds no default ones, which would join the discovery multicast group.
    Locator_t self;
    IPLocator::setIPv4(self, 127, 0, 0, 1);
    self.port = 0;
    qos.wire_protocol().builtin.metatrafficUnicastLocatorList.clear();
    qos.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(self);
  }
  config.discoveryServer_client_syncperiod = duration(timing.client_sync_s);
  config.leaseDuration_announcementperiod = duration(timing.announcement_s);
  config.leaseDuration = duration(timing.lease_s);
}

void apply_unicast_star(DiscoveryRole role, int domain, const DiscoveryTiming& timing,
                        eprosima::fastdds::dds::DomainParticipantQos& qos) {
  auto& builtin = qos.wire_protocol().builtin;
  auto& config = builtin.discovery_config;
  config.discoveryProtocol = DiscoveryProtocol_t::SIMPLE;
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.initialPeersList.clear();
  builtin.avoid_builtin_multicast = true;
  if (role == DiscoveryRole::kServer) {
    builtin.metatrafficUnicastLocatorList.push_back(server_locator(domain));
  } else {
    Locator_t self;  // port 0: the one Fast DDS computes for the participant
    IPLocator::setIPv4(self, 127, 0, 0, 1);
    self.port = 0;
    builtin.metatrafficUnicastLocatorList.push_back(self);
    builtin.initialPeersList.push_back(server_locator(domain));
    config.initial_announcements.period = duration(timing.client_sync_s);
    config.initial_announcements.count =
        static_cast<uint32_t>(std::ceil(10.0 / std::max(timing.client_sync_s, 0.01)));
  }
  config.leaseDuration_announcementperiod = duration(timing.announcement_s);
  config.leaseDuration = duration(timing.lease_s);
}

}  // namespace tacc::agent
