// The channel emulator's DDS side: a NodeHost for the tacc_agent processes (local or remote).
// It waits until every node has said hello and its endpoints are matched; each episode it
// publishes the start and waits until every live node is set up for it (its ready heartbeat);
// per frame it writes each node's Downlink and collects the Uplinks: until every live node has
// answered (virtual clock barrier, bounded by the barrier timeout) or the frame's deadline
// (realtime). With lookahead (the default) a node's uplink says which of its next uplinks it
// can tell in advance; the channel then writes its Downlink only where the claim ends or where
// it has deliveries for it, waits only where the claim ends or a round end it called idle gets
// deliveries, and fills in the uplinks the claim implies: a frame no node can act in costs no
// DDS sample. Samples from another run, episode or frame, or from a node it does not serve, are
// dropped and counted; they never touch another node's state. One host serves many episodes
// (the trainer's actor-learner mode); when it goes it tells the agents to shut down.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "agent/common/status.hpp"
#include "agent/scenario/scenario.hpp"
#include "channel_emulator/engine/node_host.hpp"

namespace tacc::agent {
class DdsParticipant;
}

namespace tacc::channel {

struct DdsHostOptions {
  int domain = 0;
  std::string profile;  // empty: the loopback-only default
  std::string interface_address;  // multi-host: the discovery server's address; empty: 127.0.0.1
  std::chrono::milliseconds barrier_timeout{2000};
  // How long connect() and begin_episode() wait after the last node that connected (was
  // ready) for the others.
  std::chrono::duration<double> discovery_timeout{20.0};
  uint64_t seed = 1;
  uint64_t run_id = 0;  // 0: accept any (agents started by hand)
  // DDS Security (agent/dds/security.hpp): the run's security directory, the channel's identity
  // in it; empty: none.
  std::string security_dir;
  int frames = 0;
  bool realtime = false;
  // Lookahead: skip the round trip to a node in the frames its last uplink's claim covers
  // (idl/tacc_dds.idl, Uplink::next_act_frame); false: every live node every frame.
  bool lookahead = true;
};

class DdsHost : public NodeHost {
 public:
  // Creates the participant and endpoints and waits for the nodes (up to the discovery timeout
  // after the last one that connected); nodes that do not connect are reported and marked down. kInvalidArgument for a scenario whose
  // frames the wire types cannot carry (agent/dds/contract.hpp bounds), kUnavailable for DDS.
  static Result<std::unique_ptr<DdsHost>> connect(const agent::Scenario& scenario,
                                                  const std::vector<int>& nodes,
                                                  const DdsHostOptions& options,
                                                  const std::atomic<bool>* stop);
  ~DdsHost() override;

  // Starts `episode` of `scenario` (resolved with `seed`; it must outlive the episode) and waits
  // until every live node is ready for it (up to the discovery timeout after the last one that
  // was); the others are reported and marked down. `policy_version`: the PolicyWeights version the agents' policy gates must use.
  Status begin_episode(const agent::Scenario& scenario, uint32_t episode, uint64_t seed,
                       uint64_t policy_version = 0);
  // Tells the agents that the episode is over.
  void end_episode();
  bool live(int node) const;
  // The host's participant, for the trainer's own topics.
  agent::DdsParticipant& participant();

  const std::vector<int>& nodes() const override;
  void send(int frame, const std::vector<Downlink>& downlinks) override;
  void collect(int frame, CollectResult& result) override;
  void mark_down(int node) override;
  void set_deadline(std::chrono::steady_clock::time_point deadline) override;
  // The nodes not live now: before the first frame, those that never connected or were not ready.
  std::vector<int> absent() const override;
  // Since connect(): frames, round trips, one-way downlinks, frames without a DDS sample.
  FrameProtocolCounts frame_protocol() const override;

  class Impl;

 private:
  explicit DdsHost(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace tacc::channel
