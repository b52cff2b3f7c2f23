// Discovery shaped like the swarm. The traffic of a run is a star through the channel, so is its
// discovery: with the shipped loopback profile the channel's participant is a Fast DDS discovery
// server on 127.0.0.1 (a port of its own per DDS domain, so two runs side by side never meet), and
// every other participant of the run (tacc_agent, tacc_trainer's learner, a hostile test
// participant) is its client. Each client announces itself to the server only, the server tells
// it about the endpoints it needs: O(N) discovery instead of Fast DDS's all-to-all simple
// discovery (every participant matching every other: ~10,000 pairs at 100 agents, which did not
// start). No multicast at all; nothing but 127.0.0.1.
// A profile file of the user's (--profile, $TACC_DDS_PROFILE: the multi-host runs of
// launch/dds/remote_example.xml) keeps the discovery it describes.
// Multi-host runs keep the shipped profile and the star, moved off loopback (DiscoveryAddresses):
// the server on the channel host's address of the swarm network, every participant's sockets on
// its own host's address there only; a client needs no address but the server's. TACC_DDS_DISCOVERY=simple keeps
// the shipped profile's simple discovery (over loopback multicast), for comparisons.
#pragma once

#include <cstdint>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <string>

#include "agent/common/status.hpp"

namespace tacc::agent {

// The part a participant plays in its run's discovery.
enum class DiscoveryRole {
  kClient,  // announces itself to the run's server (every participant but the channel)
  kServer,  // the run's discovery server (the channel emulator's DDS host)
};

// What a participant's discovery is.
enum class DiscoveryMode {
  kServer,   // the run's star: a server on 127.0.0.1:discovery_server_port(domain), clients
  kProfile,  // as the participant profile says (a user's file, or TACC_DDS_DISCOVERY=simple)
};

// The UDP port of the run's discovery server on `domain` (0-232): 7100 + domain, below every
// port Fast DDS computes for itself (7400 + 250 * domain + ...), so a run's participants never
// take another run's server port.
inline constexpr int kDiscoveryServerPortBase = 7100;
int discovery_server_port(int domain);

// The mode of a participant created from `profile_file` (empty: the shipped loopback profile,
// unless $TACC_DDS_PROFILE names another). kInvalidArgument for a TACC_DDS_DISCOVERY other than
// "server" or "simple".
Result<DiscoveryMode> discovery_mode(const std::string& profile_file);

// Periods (README, "What was measured", start-up). A client pings the server every
// `client_sync` until it answers (the channel may start after its agents), then keeps that
// period to check its endpoint matching: 0.05, 0.1 and 0.45 s started 100 agents equally fast
// within the noise of a loaded machine; 0.1 s finds a late channel within 0.1 s. Every
// participant renews its lease every `announcement`, and one silent for `lease` is dropped:
// Fast DDS's defaults, since the frame barrier, not the lease, detects a dead node, and a long
// lease cannot drop a live one on a loaded machine.
struct DiscoveryTiming {
  double client_sync_s = 0.1;
  double announcement_s = 3.0;
  double lease_s = 20.0;
};

// Where the star is. Empty: 127.0.0.1 (one machine, the default). Set for multi-host runs
// (tacc_launch --hosts, tacc_channel/tacc_agent --interface and --server): `interface` is this
// host's address on the swarm network, the only one its participant binds and sends from (the
// profile's UDPv4 transport restricted to it); `server` is the channel host's (clients only).
struct DiscoveryAddresses {
  std::string interface;
  std::string server;
  bool loopback() const { return interface.empty() && server.empty(); }
};

// An IPv4 unicast address of a host ("10.77.0.2"): not 0.0.0.0, multicast or broadcast.
// kInvalidArgument naming `what` and the address otherwise.
Status check_host_address(const std::string& what, const std::string& address);

// Restricts the profile's UDPv4 transports to `address` (a copy of each descriptor: the profile's
// own stays as loaded). kUnavailable if the profile has no UDPv4 transport.
Status restrict_transports(const std::string& address,
                           eprosima::fastdds::dds::DomainParticipantQos& qos);

// Turns `qos` (from the participant profile) into the run's server or its client on `domain`:
// the server's locator 127.0.0.1:discovery_server_port(domain) (or `addresses`': the server's on
// `interface`, a client's to `server`) and GUID prefix (Fast DDS's default server prefix for id
// `domain`), the timing. Transports stay as the profile has them (restrict_transports).
void apply_discovery_server(DiscoveryRole role, int domain, const DiscoveryTiming& timing,
                            eprosima::fastdds::dds::DomainParticipantQos& qos,
                            const DiscoveryAddresses& addresses = {});

}  // namespace tacc::agent
