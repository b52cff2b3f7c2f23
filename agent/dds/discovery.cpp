#include "agent/dds/discovery.hpp"

#include <arpa/inet.h>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "agent/dds/shared_memory.hpp"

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

// `address` (checked by the caller), or 127.0.0.1 if empty.
Locator_t locator(const std::string& address, uint32_t port) {
  Locator_t loc;
  if (address.empty())
    IPLocator::setIPv4(loc, 127, 0, 0, 1);
  else
    IPLocator::setIPv4(loc, address);
  loc.port = port;
  return loc;
}

Locator_t server_locator(int domain, const std::string& address) {
  return locator(address, static_cast<uint32_t>(discovery_server_port(domain)));
}

// A UDP port the kernel has just found free on `address` (empty: 127.0.0.1); 0 if none.
int free_udp_port(const std::string& address) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return 0;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (!address.empty() && inet_pton(AF_INET, address.c_str(), &addr.sin_addr) != 1) {
    close(fd);
    return 0;
  }
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  int port = 0;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0)
    port = ntohs(addr.sin_port);
  close(fd);
  return port;
}

// A listening locator on `address` (empty: 127.0.0.1) at a port the kernel has just found free
// (0, the port Fast DDS computes, if it found none).
Locator_t own_locator(const std::string& address) {
  return locator(address, static_cast<uint32_t>(free_udp_port(address)));
}

// The participant's user data locators: UDP on `address` at a kernel-picked port, and the
// shared-memory ones (if `qos` lists that transport) at the same port number.
void set_data_locators(const std::string& address,
                       eprosima::fastdds::dds::DomainParticipantQos& qos) {
  auto& data = qos.wire_protocol().default_unicast_locator_list;
  data.clear();
  const Locator_t udp = own_locator(address);
  data.push_back(udp);
  if (udp.port != 0) add_shared_memory_locators(udp.port, qos);
}

}  // namespace

int free_loopback_udp_port() { return free_udp_port(""); }

Status check_host_address(const std::string& what, const std::string& address) {
  in_addr a{};
  if (inet_pton(AF_INET, address.c_str(), &a) != 1)
    return Error::invalid_argument(what + ": '" + address +
                                   "' is not an IPv4 address (four numbers, 10.77.0.2)");
  const uint32_t h = ntohl(a.s_addr);
  if (h == 0 || h == 0xffffffffu || (h >> 28) == 0xe)
    return Error::invalid_argument(what + ": " + address +
                                   " is not a host's unicast address (0.0.0.0, broadcast or "
                                   "multicast)");
  return {};
}

Status restrict_transports(const std::string& address,
                           eprosima::fastdds::dds::DomainParticipantQos& qos) {
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
  bool any = false;
  for (auto& t : qos.transport().user_transports) {
    auto udp = std::dynamic_pointer_cast<UDPv4TransportDescriptor>(t);
    if (!udp) continue;
    auto copy = std::make_shared<UDPv4TransportDescriptor>(*udp);
    copy->interfaceWhiteList = {address};
    t = copy;
    any = true;
  }
  if (!any) return Error::unavailable("the DDS profile has no UDPv4 transport to put on " + address);
  return {};
}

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
                            eprosima::fastdds::dds::DomainParticipantQos& qos,
                            const DiscoveryAddresses& addresses) {
  const std::string& self = addresses.interface;
  auto& config = qos.wire_protocol().builtin.discovery_config;
  GuidPrefix_t prefix;
  eprosima::fastdds::rtps::get_server_client_default_guidPrefix(domain, prefix);
  if (role == DiscoveryRole::kServer) {
    config.discoveryProtocol = DiscoveryProtocol_t::SERVER;
    qos.wire_protocol().prefix = prefix;
    qos.wire_protocol().builtin.metatrafficUnicastLocatorList.clear();
    qos.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(
        server_locator(domain, self));
    set_data_locators(self, qos);
  } else {
    config.discoveryProtocol = DiscoveryProtocol_t::CLIENT;
    RemoteServerAttributes server;
    server.guidPrefix = prefix;
    server.metatrafficUnicastLocatorList.push_back(server_locator(domain, addresses.server));
    config.m_DiscoveryServers.clear();
    config.m_DiscoveryServers.push_back(server);
    // Listening locators of its own, so that Fast DDS adds no default ones (which would join
    // the discovery multicast group).
    qos.wire_protocol().builtin.metatrafficUnicastLocatorList.clear();
    qos.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(own_locator(self));
    set_data_locators(self, qos);
  }
  config.discoveryServer_client_syncperiod = duration(timing.client_sync_s);
  config.leaseDuration_announcementperiod = duration(
      role == DiscoveryRole::kServer ? timing.server_announcement_s : timing.announcement_s);
  if (role == DiscoveryRole::kServer) config.initial_announcements.count = 0;
  config.leaseDuration =
      duration(role == DiscoveryRole::kServer ? timing.lease_s : timing.client_lease_s);
}

void apply_unicast_star(DiscoveryRole role, int domain, const DiscoveryTiming& timing,
                        eprosima::fastdds::dds::DomainParticipantQos& qos,
                        const DiscoveryAddresses& addresses) {
  const std::string& self = addresses.interface;
  auto& builtin = qos.wire_protocol().builtin;
  auto& config = builtin.discovery_config;
  config.discoveryProtocol = DiscoveryProtocol_t::SIMPLE;
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.initialPeersList.clear();
  builtin.avoid_builtin_multicast = true;
  if (role == DiscoveryRole::kServer) {
    builtin.metatrafficUnicastLocatorList.push_back(server_locator(domain, self));
  } else {
    // Ports the kernel picks, as for the discovery server's clients: Fast DDS's own probing
    // gives up after about 100 participants on one domain.
    builtin.metatrafficUnicastLocatorList.push_back(own_locator(self));
    set_data_locators(self, qos);
    builtin.initialPeersList.push_back(server_locator(domain, addresses.server));
    config.initial_announcements.period = duration(timing.client_sync_s);
    config.initial_announcements.count =
        static_cast<uint32_t>(std::ceil(10.0 / std::max(timing.client_sync_s, 0.01)));
  }
  config.leaseDuration_announcementperiod = duration(timing.announcement_s);
  config.leaseDuration = duration(timing.lease_s);
}

}  // namespace tacc::agent
