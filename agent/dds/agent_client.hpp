// One UAV as a DDS client of the channel (the whole of tacc_agent). It finds the channel, says
// hello, and answers every Downlink of an episode with one Uplink from its AgentNode; then it
// ends, or (episodes 0 or N) waits for the next episode start. A policy gate also follows the
// trainer's weights topic: between episodes it swaps to the newest valid PolicyWeights (a bad
// sample is refused with the reason and the old policy stays), and waits for the version the
// episode start asks for. With `experience` it publishes every gate decision, numbered, on the
// experience topic, and an episode end with the count. Topics and profiles: agent/dds/contract.hpp.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "agent/common/status.hpp"
#include "agent/gate/policy_follower.hpp"
#include "agent/node/agent_node.hpp"
#include "idl/dds/tacc_dds.h"
#include "idl/scenario.pb.h"

namespace eprosima::fastdds::dds {
class DataReader;
class DataWriter;
}  // namespace eprosima::fastdds::dds

namespace tacc::agent {

class DdsParticipant;

struct AgentClientOptions {
  int node = 0;               // this UAV, in [0, agents of the scenario)
  std::string scenario_path;  // scenario file (JSON); each episode resolves it with its seed
  int domain = 0;             // DDS domain, [0, 232]
  std::string profile;        // DDS profiles file; empty: the loopback-only default
  // Multi-host runs (agent/dds/discovery.hpp): this host's address on the swarm network and the
  // channel host's (its discovery server). Empty: 127.0.0.1.
  std::string interface_address, server_address;
  uint64_t run_id = 0;        // follow only this run's samples; 0: any run
  std::string security_dir;   // DDS Security (agent/dds/security.hpp); empty: none
  double timeout_s = 30.0;    // discovery, a silent channel, policy weights (seconds, > 0)
  GateOptions gate;           // greedy and record are set from `greedy` and `experience`
  int episodes = 1;           // 0: as many as the channel starts, until it shuts the swarm down
  bool experience = false;    // publish every gate decision (policy gates only)
  bool greedy = false;        // the policy's more likely action (policy gates only)
  bool quiet = false;         // no progress lines (weights taken, episodes started and done)
  bool help = false;          // --help: nothing to run
  bool version = false;       // --version: nothing to run
};

// The combinations a run refuses: experience or greedy without a policy gate.
Status validate(const AgentClientOptions& options);

class AgentClient {
 public:
  // `stop` (may be null; it must outlive the client) is polled, so a signal handler may set it.
  AgentClient(const AgentClientOptions& options, const std::atomic<bool>* stop);
  ~AgentClient();
  AgentClient(const AgentClient&) = delete;
  AgentClient& operator=(const AgentClient&) = delete;

  // Serves the episodes; once. OK when they are done or the channel shut the swarm down.
  // Errors: kInvalidArgument / kNotFound for options, a scenario that does not load or validate
  // or that the channel resolves differently (an episode mismatch); kUnavailable for DDS that
  // cannot be set up, no channel, a channel gone silent, missing policy weights; kInterrupted
  // when `stop` was set (after the last uplinks and experience were acknowledged, if it got there).
  Status run();

 private:
  bool stopping() const { return stop_ && stop_->load(); }
  template <typename Cond>
  bool wait_until(Cond cond) const;

  Status load_scenario();
  // The participant and the frame and episode endpoints.
  Status connect();
  // The weights reader of a policy gate, the experience writer.
  Status connect_training();
  Status say_hello();
  // Offers every new PolicyWeights sample of the run to the follower.
  void drain_weights();
  // Takes the control samples of the run: shutdown, stops, and the next start.
  void poll_control();
  bool control_alive() const;
  // The next episode's start; nullopt when stopped or shut down.
  Result<std::optional<dds::EpisodeControl>> wait_for_start();
  Status serve_episode(const dds::EpisodeControl& start);
  // The policy gate of `episode`: weights of at least version `want`.
  Status take_policy(uint32_t episode, uint64_t want, GateOptions* gate);
  // The frame loop; the number of the last frame answered.
  Result<int> answer_frames(AgentNode& node, uint64_t run, uint32_t episode, int frames);
  // Steps `node` up to the downlink's frame (frames skipped by lookahead or lost on the way,
  // without deliveries) and writes the uplinks the channel waits for, each with the node's
  // lookahead claim; `*expected` is the next frame to step.
  void answer(AgentNode& node, const dds::Downlink& down, uint64_t run, uint32_t episode,
              int frames, int* expected);
  void publish_experience(const AgentNode& node, uint64_t run, uint32_t episode);

  AgentClientOptions options_;
  GateOptions gate_;
  const std::atomic<bool>* stop_;
  idl::Scenario file_;
  std::unique_ptr<DdsParticipant> participant_;
  eprosima::fastdds::dds::DataWriter* uplink_ = nullptr;
  eprosima::fastdds::dds::DataWriter* heartbeat_ = nullptr;
  eprosima::fastdds::dds::DataReader* downlink_ = nullptr;
  eprosima::fastdds::dds::DataReader* control_ = nullptr;
  eprosima::fastdds::dds::DataReader* weights_ = nullptr;     // policy gates
  eprosima::fastdds::dds::DataWriter* experience_ = nullptr;  // with `experience`
  dds::Heartbeat hello_;
  dds::Heartbeat ready_;  // of the episode being served
  PolicyFollower follower_;
  // Episode control. A start for a later episode that arrives early is kept for the next turn.
  std::optional<dds::EpisodeControl> next_start_;
  bool shutdown_ = false;
  int64_t last_episode_ = -1;
  int64_t stopped_episode_ = -1;  // the last episode the channel said was over
  uint64_t sequence_ = 0;         // of the experience samples
  int served_ = 0;
  bool lookahead_ = false;  // of the episode being served (EpisodeControl::lookahead)
  dds::Downlink down_;
  dds::Uplink up_;
};

}  // namespace tacc::agent
