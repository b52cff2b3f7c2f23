// The run's discovery star (agent/dds/discovery.hpp): which participants use it, the server's
// port per domain, the shared-memory transport next to it, and a server and its client finding
// each other on loopback (this file's DDS traffic stays on 127.0.0.1, on a domain the test holds
// with tacc_launch's lock file).
#include "agent/dds/discovery.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "agent/dds/contract.hpp"
#include "agent/dds/dds_participant.hpp"
#include "agent/dds/shared_memory.hpp"
#include "idl/dds/tacc_ddsPubSubTypes.h"
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

namespace tacc::agent {
namespace {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

// Sets an environment variable for the scope of a test, and puts back what was there.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value)
      setenv(name, value, 1);
    else
      unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_)
      setenv(name_, old_->c_str(), 1);
    else
      unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// A DDS domain no run uses meanwhile: tacc_launch's lock file (/tmp/tacc-dds-domain-D.lock).
class HeldDomain {
 public:
  HeldDomain() {
    for (int d = 120; d <= 232 && domain_ < 0; ++d) {
      const std::string path = "/tmp/tacc-dds-domain-" + std::to_string(d) + ".lock";
      const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
      if (fd >= 0 && flock(fd, LOCK_EX | LOCK_NB) == 0) {
        fd_ = fd;
        domain_ = d;
      } else if (fd >= 0) {
        close(fd);
      }
    }
  }
  ~HeldDomain() {
    if (fd_ >= 0) close(fd_);
  }
  int domain() const { return domain_; }

 private:
  int fd_ = -1;
  int domain_ = -1;
};

// The shipped profile's star (no discovery or profile variable) on a domain of its own.
struct ShippedStar {
  ScopedEnv no_mode{"TACC_DDS_DISCOVERY", nullptr};
  ScopedEnv no_profile{"TACC_DDS_PROFILE", nullptr};
  HeldDomain held;
};

DdsConfig config_for(int domain, DiscoveryRole role) {
  DdsConfig c;
  c.domain = domain;
  c.discovery = role;
  return c;
}

// Waits (up to 10 s) until the writer has `n` matched readers.
int wait_matched(DataWriter* w, int n) {
  PublicationMatchedStatus pm;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (w->get_publication_matched_status(pm),
         pm.current_count < n && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return pm.current_count;
}

TEST(Discovery, EachDomainHasItsOwnServerPortBelowFastDdsOwnPorts) {
  std::set<int> ports;
  for (int d = 0; d <= 232; ++d) {
    const int p = discovery_server_port(d);
    EXPECT_LT(p, 7400) << "domain " << d;  // Fast DDS computes 7400 + 250 d + ... for itself
    EXPECT_GT(p, 1024) << "domain " << d;
    ports.insert(p);
  }
  EXPECT_EQ(ports.size(), 233u);
  EXPECT_EQ(discovery_server_port(17), 7117);
}

TEST(Discovery, TheShippedProfileUsesTheServerAProfileOfTheUsersItsOwn) {
  ScopedEnv no_mode("TACC_DDS_DISCOVERY", nullptr);
  ScopedEnv no_profile("TACC_DDS_PROFILE", nullptr);
  EXPECT_EQ(*discovery_mode(""), DiscoveryMode::kServer);
  EXPECT_EQ(*discovery_mode("/somewhere/remote.xml"), DiscoveryMode::kProfile);
  {
    ScopedEnv user("TACC_DDS_PROFILE", "/somewhere/remote.xml");
    EXPECT_EQ(*discovery_mode(""), DiscoveryMode::kProfile);
  }
  {
    ScopedEnv simple("TACC_DDS_DISCOVERY", "simple");
    EXPECT_EQ(*discovery_mode(""), DiscoveryMode::kProfile);
  }
  {
    ScopedEnv server("TACC_DDS_DISCOVERY", "server");
    EXPECT_EQ(*discovery_mode(""), DiscoveryMode::kServer);
  }
}

TEST(Discovery, AnUnknownModeIsBadInputThatNamesTheVariable) {
  ScopedEnv bad("TACC_DDS_DISCOVERY", "multicast");
  auto m = discovery_mode("");
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, Code::kInvalidArgument);
  EXPECT_EQ(m.error().message, "TACC_DDS_DISCOVERY: must be server or simple, got 'multicast'");
  auto p = DdsParticipant::create(config_for(0, DiscoveryRole::kClient), "bad");
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().code, Code::kInvalidArgument);
}

// A heartbeat written by `from` reaches a reader of `to` (the two match within 10 s).
void expect_heartbeat_crosses(DdsParticipant& from, DdsParticipant& to) {
  auto ft = from.topic(kHeartbeatTopic, TypeSupport(new dds::HeartbeatPubSubType()));
  auto tt = to.topic(kHeartbeatTopic, TypeSupport(new dds::HeartbeatPubSubType()));
  ASSERT_TRUE(ft && tt);
  auto w = from.writer(*ft, kStateWriterProfile);
  auto r = to.reader(*tt, kStateReaderProfile);
  ASSERT_TRUE(w && r);
  ASSERT_EQ(wait_matched(*w, 1), 1);
  dds::Heartbeat hb;
  hb.node(7);
  ASSERT_TRUE((*w)->write(&hb));
  ASSERT_TRUE((*r)->wait_for_unread_message(eprosima::fastrtps::Duration_t(10, 0)));
  dds::Heartbeat got;
  SampleInfo info;
  ASSERT_EQ((*r)->take_next_sample(&got, &info), ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(got.node(), 7);
}

TEST(Discovery, AClientFindsItsDomainsServerAndNoOtherServerStarts) {
  ShippedStar star;
  ASSERT_GE(star.held.domain(), 0) << "no free DDS domain";
  const int d = star.held.domain();
  // The client first: an agent may start before its channel; it keeps asking for the server.
  auto client = DdsParticipant::create(config_for(d, DiscoveryRole::kClient), "client");
  ASSERT_TRUE(client) << client.error().message;
  EXPECT_EQ((*client)->discovery_mode(), DiscoveryMode::kServer);
  auto server = DdsParticipant::create(config_for(d, DiscoveryRole::kServer), "server");
  ASSERT_TRUE(server) << server.error().message;
  // A second server of the same domain cannot take its port, and says which.
  auto twin = DdsParticipant::create(config_for(d, DiscoveryRole::kServer), "twin");
  ASSERT_FALSE(twin);
  EXPECT_EQ(twin.error().code, Code::kUnavailable);
  EXPECT_NE(twin.error().message.find("127.0.0.1:" + std::to_string(discovery_server_port(d))),
            std::string::npos)
      << twin.error().message;

  expect_heartbeat_crosses(**client, **server);
}

// UDP sockets bound to 127.0.0.1 at the given ports (those already taken are skipped).
class TakenPorts {
 public:
  explicit TakenPorts(const std::vector<int>& ports) {
    for (int port : ports) {
      const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
      sockaddr_in addr{};
      addr.sin_family = AF_INET;
      addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      addr.sin_port = htons(static_cast<uint16_t>(port));
      if (fd >= 0 && bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0)
        fds_.push_back(fd);
      else if (fd >= 0)
        close(fd);
    }
  }
  ~TakenPorts() {
    for (int fd : fds_) close(fd);
  }
  size_t size() const { return fds_.size(); }

 private:
  std::vector<int> fds_;
};

TEST(Discovery, TheKernelPicksAFreeLoopbackPort) {
  const int port = free_loopback_udp_port();
  ASSERT_GT(port, 0);
  TakenPorts taken({port});
  EXPECT_EQ(taken.size(), 1u);  // it was free
}

// What 101 other processes of the run do to a participant's ports: each takes Fast DDS's port
// for participant k = 0, 1, ... (every process numbers its participants from 0), and Fast DDS
// probes only 100 more. A client and the server still find each other and exchange a sample.
TEST(Discovery, ParticipantsBeyondAHundredOnADomainStillListen) {
  ShippedStar star;
  ASSERT_GE(star.held.domain(), 0) << "no free DDS domain";
  const int d = star.held.domain();
  std::vector<int> fast_dds_ports;
  for (int k = 0; k <= 101; ++k)
    for (int offset : {10, 11})  // discovery (metatraffic) and data unicast
      if (const int p = 7400 + 250 * d + offset + 2 * k; p <= 65535) fast_dds_ports.push_back(p);
  TakenPorts others(fast_dds_ports);
  ASSERT_GT(others.size(), 150u);
  auto server = DdsParticipant::create(config_for(d, DiscoveryRole::kServer), "server");
  ASSERT_TRUE(server) << server.error().message;
  auto client = DdsParticipant::create(config_for(d, DiscoveryRole::kClient), "client");
  ASSERT_TRUE(client) << client.error().message;
  expect_heartbeat_crosses(**client, **server);
}

TEST(Discovery, AClientOfAnotherDomainNeverMeetsTheServer) {
  ScopedEnv no_mode("TACC_DDS_DISCOVERY", nullptr);
  ScopedEnv no_profile("TACC_DDS_PROFILE", nullptr);
  HeldDomain a, b;
  ASSERT_GE(a.domain(), 0);
  ASSERT_GE(b.domain(), 0);
  auto server = DdsParticipant::create(config_for(a.domain(), DiscoveryRole::kServer), "server");
  auto other = DdsParticipant::create(config_for(b.domain(), DiscoveryRole::kClient), "other");
  ASSERT_TRUE(server && other);
  auto ot = (*other)->topic(kHeartbeatTopic, TypeSupport(new dds::HeartbeatPubSubType()));
  auto st = (*server)->topic(kHeartbeatTopic, TypeSupport(new dds::HeartbeatPubSubType()));
  ASSERT_TRUE(ot && st);
  auto w = (*other)->writer(*ot, kStateWriterProfile);
  auto r = (*server)->reader(*st, kStateReaderProfile);
  ASSERT_TRUE(w && r);
  // Ten client sync periods: long enough for a client of the right domain (previous test).
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  PublicationMatchedStatus pm;
  (*w)->get_publication_matched_status(pm);
  EXPECT_EQ(pm.current_count, 0);
}

// Multi-host runs: the star on the swarm network's addresses. Only QoS is inspected here (no
// participant is created with them: that is the MultiHost integration test, in namespaces).
TEST(Discovery, HostAddressesAreUnicastIPv4AndTheErrorNamesTheFlag) {
  EXPECT_TRUE(check_host_address("--interface", "10.77.0.2"));
  for (const char* bad : {"board1", "10.77.0", "10.77.0.256", "0.0.0.0", "255.255.255.255",
                          "224.0.0.1", "239.255.0.1"}) {
    auto st = check_host_address("--server", bad);
    ASSERT_FALSE(st) << bad;
    EXPECT_EQ(st.error().code, Code::kInvalidArgument);
    EXPECT_EQ(st.error().message.rfind("--server: ", 0), 0u) << st.error().message;
  }
}

std::string address_of(const eprosima::fastrtps::rtps::Locator_t& l) {
  return eprosima::fastrtps::rtps::IPLocator::toIPv4string(l) + ":" + std::to_string(l.port);
}

TEST(Discovery, TheStarMovesToTheSwarmNetworksAddressesAndStaysOnLoopbackOtherwise) {
  const int d = 17;
  const std::string port = std::to_string(discovery_server_port(d));
  DomainParticipantQos server, client, local;
  apply_discovery_server(DiscoveryRole::kServer, d, {}, server, {"10.77.0.1", ""});
  apply_discovery_server(DiscoveryRole::kClient, d, {}, client, {"10.77.0.2", "10.77.0.1"});
  apply_discovery_server(DiscoveryRole::kClient, d, {}, local);
  const auto& sb = server.wire_protocol().builtin;
  ASSERT_EQ(sb.metatrafficUnicastLocatorList.size(), 1u);
  EXPECT_EQ(address_of(*sb.metatrafficUnicastLocatorList.begin()), "10.77.0.1:" + port);
  const auto& cb = client.wire_protocol().builtin;
  ASSERT_EQ(cb.discovery_config.m_DiscoveryServers.size(), 1u);
  const auto& remote = cb.discovery_config.m_DiscoveryServers.front();
  ASSERT_EQ(remote.metatrafficUnicastLocatorList.size(), 1u);
  EXPECT_EQ(address_of(*remote.metatrafficUnicastLocatorList.begin()), "10.77.0.1:" + port);
  // Its own ports are the kernel's on that address (none here, where 10.77.0.2 is not an address:
  // 0, Fast DDS's own).
  EXPECT_EQ(address_of(*cb.metatrafficUnicastLocatorList.begin()), "10.77.0.2:0");
  const auto& lb = local.wire_protocol().builtin;
  EXPECT_EQ(address_of(*lb.discovery_config.m_DiscoveryServers.front()
                           .metatrafficUnicastLocatorList.begin()),
            "127.0.0.1:" + port);
  EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(*lb.metatrafficUnicastLocatorList.begin()),
            "127.0.0.1");
}

TEST(Discovery, TheShippedTransportIsRestrictedToTheHostsAddressInACopy) {
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
  auto* factory = DomainParticipantFactory::get_instance();
  factory->load_XML_profiles_file(default_dds_profile_file());  // (again: Fast DDS keeps the first)
  DomainParticipantQos qos;
  ASSERT_EQ(factory->get_participant_qos_from_profile(kParticipantProfile, qos),
            ReturnCode_t::RETCODE_OK);
  ASSERT_TRUE(restrict_transports("10.77.0.2", qos));
  // The profile's UDPv4 transport and its shared memory (which create() drops for such a run).
  ASSERT_EQ(qos.transport().user_transports.size(), 2u);
  const auto udp_of = [](const DomainParticipantQos& q) {
    std::shared_ptr<UDPv4TransportDescriptor> out;
    for (const auto& t : q.transport().user_transports)
      if (auto u = std::dynamic_pointer_cast<UDPv4TransportDescriptor>(t)) out = u;
    return out;
  };
  auto udp = udp_of(qos);
  ASSERT_TRUE(udp);
  EXPECT_EQ(udp->interfaceWhiteList, std::vector<std::string>{"10.77.0.2"});
  EXPECT_EQ(udp->receiveBufferSize, 4194304u);  // the profile's, kept
  DomainParticipantQos again;  // the profile itself is as loaded
  ASSERT_EQ(factory->get_participant_qos_from_profile(kParticipantProfile, again),
            ReturnCode_t::RETCODE_OK);
  auto shipped = udp_of(again);
  ASSERT_TRUE(shipped);
  EXPECT_EQ(shipped->interfaceWhiteList, std::vector<std::string>{"127.0.0.1"});
  DomainParticipantQos none;
  none.transport().user_transports.clear();
  EXPECT_EQ(restrict_transports("10.77.0.2", none).error().code, Code::kUnavailable);
}

TEST(Discovery, AddressesNeedTheShippedStarAndBothOfAClientsAddresses) {
  ScopedEnv no_mode("TACC_DDS_DISCOVERY", nullptr);
  ScopedEnv no_profile("TACC_DDS_PROFILE", nullptr);
  DdsConfig c = config_for(0, DiscoveryRole::kClient);
  c.addresses = {"10.77.0.2", ""};
  auto p = DdsParticipant::create(c, "no server");
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().code, Code::kInvalidArgument);
  EXPECT_NE(p.error().message.find("needs --server"), std::string::npos) << p.error().message;
  c.addresses = {"10.77.0.2", "10.77.0.999"};
  p = DdsParticipant::create(c, "bad server");
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("--server: '10.77.0.999'"), std::string::npos);
  // An address this host does not have (TEST-NET-3, never assigned) is named with the host's.
  c.addresses = {"203.0.113.77", "10.77.0.1"};
  p = DdsParticipant::create(c, "not here");
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().code, Code::kInvalidArgument);
  EXPECT_NE(p.error().message.find("--interface: 203.0.113.77 is not an address of this host"),
            std::string::npos)
      << p.error().message;
  EXPECT_NE(p.error().message.find("127.0.0.1 (lo)"), std::string::npos) << p.error().message;
  {
    ScopedEnv simple("TACC_DDS_DISCOVERY", "simple");
    c.addresses = {"10.77.0.2", "10.77.0.1"};
    p = DdsParticipant::create(c, "simple");
    ASSERT_FALSE(p);
    EXPECT_EQ(p.error().code, Code::kInvalidArgument);
    EXPECT_NE(p.error().message.find("shipped profile's discovery server"), std::string::npos);
  }
}

// Fast DDS's shared-memory transport in the shipped profile (agent/dds/shared_memory.hpp): on by
// default, off with TACC_DDS_TRANSPORT=udp, and listening at the participant's kernel-picked UDP
// data port, next to its UDP locator; discovery stays on UDP.
DomainParticipantQos shipped_qos() {
  auto* factory = DomainParticipantFactory::get_instance();
  factory->load_XML_profiles_file(default_dds_profile_file());
  DomainParticipantQos qos;
  EXPECT_EQ(factory->get_participant_qos_from_profile(kParticipantProfile, qos),
            ReturnCode_t::RETCODE_OK);
  return qos;
}

TEST(SharedMemory, OnByDefaultOffWithUdpAndAnythingElseIsRefusedByName) {
  for (const char* value : {static_cast<const char*>(nullptr), "udp", "shm"}) {
    ScopedEnv env("TACC_DDS_TRANSPORT", value);
    auto w = shared_memory_wanted();
    ASSERT_TRUE(w);
    EXPECT_EQ(*w, !value || std::string(value) == "shm") << (value ? value : "unset");
  }
  ScopedEnv bad("TACC_DDS_TRANSPORT", "tcp");
  auto w = shared_memory_wanted();
  ASSERT_FALSE(w);
  EXPECT_EQ(w.error().code, Code::kInvalidArgument);
  EXPECT_EQ(w.error().message, "TACC_DDS_TRANSPORT: must be shm or udp, got 'tcp'");
}

TEST(SharedMemory, TheShippedProfileListsItAndDroppingItKeepsUdp) {
  auto qos = shipped_qos();
  EXPECT_TRUE(has_shared_memory(qos));
  drop_shared_memory(qos);
  EXPECT_FALSE(has_shared_memory(qos));
  ASSERT_EQ(qos.transport().user_transports.size(), 1u);
  EXPECT_TRUE(std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
      qos.transport().user_transports[0]));
}

TEST(SharedMemory, DataListensAtTheKernelPickedPortOverBothTransports) {
  for (DiscoveryRole role : {DiscoveryRole::kServer, DiscoveryRole::kClient}) {
    auto qos = shipped_qos();
    apply_discovery_server(role, 17, {}, qos);
    const auto& data = qos.wire_protocol().default_unicast_locator_list;
    ASSERT_EQ(data.size(), 2u);
    const auto& udp = *data.begin();
    const auto& shm = *(data.begin() + 1);
    EXPECT_EQ(udp.kind, LOCATOR_KIND_UDPv4);
    EXPECT_EQ(shm.kind, LOCATOR_KIND_SHM);
    EXPECT_NE(udp.port, 0u);
    EXPECT_EQ(shm.port, udp.port);
    // Discovery stays on UDP only.
    for (const auto& l : qos.wire_protocol().builtin.metatrafficUnicastLocatorList)
      EXPECT_EQ(l.kind, LOCATOR_KIND_UDPv4);
  }
  auto udp_only = shipped_qos();
  drop_shared_memory(udp_only);
  apply_discovery_server(DiscoveryRole::kClient, 17, {}, udp_only);
  EXPECT_EQ(udp_only.wire_protocol().default_unicast_locator_list.size(), 1u);
}

}  // namespace
}  // namespace tacc::agent
