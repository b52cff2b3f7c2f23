// Discovery shaped like the swarm. The traffic of a run is a star through the channel, so is its
// discovery: with the shipped loopback profile the channel's participant is a Fast DDS discovery
// server on 127.0.0.1 (a port of its own per DDS domain, so two runs side by side never meet), and
// every other participant of the run (tacc_agent, tacc_trainer's learner, a hostile test
// participant) is its client. Each client announces itself to the server only, the server tells
// it about the endpoints it needs: O(N) discovery instead of Fast DDS's all-to-all simple
// discovery (every participant matching every other: ~10,000 pairs at 100 agents, which did not
// start). No multicast at all; nothing but 127.0.0.1.
// A profile file of the user's (--profile, $TACC_DDS_PROFILE: the multi-host runs of
// launch/dds/remote_example.xml) keeps the discovery it describes. TACC_DDS_DISCOVERY=simple keeps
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
// The server announces itself only every `server_announcement_s`, with no burst of initial
// announcements: Fast DDS 2.9.1's server sends that announcement straight to every client its
// database knows, and its listener enters a new client in the database before it opens the
// client's locators for sending (PDPServerListener::onNewCacheChangeAdded: discovery_db().update
// before assignRemoteEndpoints); an announcement in between aborts the channel on the assertion
// OutputTrafficManager.hpp:87 (Debian's build keeps assertions; Fast DDS fixed it upstream, issue
// #5704). Clients arrive only during start-up, which this first announcement comes after; the
// server's frames and acknowledgements renew its lease with the clients meanwhile (every message
// does), and a period of half the lease keeps it alive when it is idle.
struct DiscoveryTiming {
  double client_sync_s = 0.1;
  double announcement_s = 3.0;
  double lease_s = 20.0;
  double server_announcement_s = 10.0;
  // The lease a client announces (how long the server keeps a silent client): long, so that the
  // server's lease check of a client (a timer per client) is not due during a run of up to two
  // minutes. Fast DDS 2.9.1 can run that timer for a client it is removing at that moment
  // (PDP::check_remote_participant_liveliness asserts the proxy still has its GUID, PDP.cpp:1140):
  // with 200 agents leaving at the end of a run, seen in 1 of 10 launches with the 20 s lease.
  // The server's own lease stays `lease_s`: agents notice a dead channel after it.
  double client_lease_s = 120.0;
};

// Where the star is. Empty: 127.0.0.1 (one machine, the default). Set for multi-host runs
// (tacc_launch --hosts, tacc_channel/tacc_agent --interface and --server): `interface` is this
// host's address on the swarm network, the only one its participant binds and sends from (the
// profile's UDPv4 transport restricted to it, its listening locators there); `server` is the
// channel host's (clients only).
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

// A UDP port on 127.0.0.1 that the kernel has just found free (bound to port 0 and released);
// 0 if it found none.
int free_loopback_udp_port();

// Turns `qos` (from the participant profile) into the run's server or its client on `domain`:
// the server's locator 127.0.0.1:discovery_server_port(domain) and GUID prefix (Fast DDS's
// default server prefix for id `domain`), the timing. Transports stay as the profile has them.
// Every other listening port (a client's discovery port, every participant's data port) is one
// the kernel picks (free_loopback_udp_port), not Fast DDS's 7410 + 250 * domain + 2 * k: each
// process numbers its participants from 0, so Fast DDS's k is 0 in every agent and each one
// probes k = 0, 1, 2, ... until a bind succeeds, giving up after 100 tries
// (RTPSParticipantImpl::createReceiverResources, mutation_tries). Measured with 200 agents: 98
// got both ports, 5 one, 97 none (deaf participants: "no channel found"), the ~100-participant
// wall of start-up. A port taken between the kernel's pick and Fast DDS's bind falls back to
// that probing. With `addresses` (multi-host runs) the server is on interface:7100+D, a client
// asks server:7100+D, and the listening ports are the kernel's on `interface`.
void apply_discovery_server(DiscoveryRole role, int domain, const DiscoveryTiming& timing,
                            eprosima::fastdds::dds::DomainParticipantQos& qos,
                            const DiscoveryAddresses& addresses = {});

// The run's star with DDS Security. Fast DDS 2.9.1's discovery server does not authenticate
// its clients (a secure discovery server came with 2.10: measured, no client of a secured server
// was ever matched), so a secured run's star is Fast DDS's simple discovery over unicast only:
// the channel listens on 127.0.0.1:discovery_server_port(domain) and announces itself to no one
// until a participant announces itself there; every other participant announces itself to that
// address only (every client_sync for the first 10 s, so a late channel is found quickly). The
// channel answers each newcomer at once; clients never hear of each other, so each one
// authenticates with the channel only (N handshakes, not N^2). No multicast at all.
// `addresses` as for apply_discovery_server.
void apply_unicast_star(DiscoveryRole role, int domain, const DiscoveryTiming& timing,
                        eprosima::fastdds::dds::DomainParticipantQos& qos,
                        const DiscoveryAddresses& addresses = {});

}  // namespace tacc::agent
