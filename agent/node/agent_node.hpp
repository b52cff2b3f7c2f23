// A UAV on the frame clock: the allocation agent plus its computation time and its transmit
// decision. The same object runs as a virtual node inside the channel emulator and inside the
// tacc_agent process, so a run is the same whichever hosts it.
//
// Each frame f the node gets what the channel delivered to it during frame f - 1 and answers
// with its Uplink for f. A computation round takes c frames, drawn per round from
// [compute_frames_min, compute_frames_max] with a stream keyed by (episode seed, node, round);
// during a round the node answers busy and buffers deliveries; when the round ends it merges
// everything buffered (in delivery order), rebuilds its bundle, decides whether to transmit and
// starts the next round. Thread-compatible.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "agent/allocation/allocation_agent.hpp"
#include "agent/gate/gate_policy.hpp"
#include "agent/gate/observation.hpp"
#include "agent/scenario/scenario.hpp"

namespace tacc::agent {

enum class NodeStatus : uint8_t {
  kBusy = 0,     // computing; nothing new this frame
  kDecided = 1,  // a round ended this frame (transmit says what the gate chose)
  kDown = 2,     // used by the channel for nodes that stopped answering
};
const char* to_string(NodeStatus s);

// A broadcast as it left the channel: its bytes, and their decoding, done once for all the
// receivers that share the object (the decoding of the same bytes with the same limits is the
// same for every receiver of a swarm). Not thread-safe: share only within one thread.
class WireMessage {
 public:
  explicit WireMessage(std::vector<uint8_t> bytes) : bytes_(std::move(bytes)) {}
  const std::vector<uint8_t>& bytes() const { return bytes_; }
  const Result<BidMessage>& decoded(const DecodeLimits& limits) const;

 private:
  std::vector<uint8_t> bytes_;
  mutable std::optional<Result<BidMessage>> decoded_;
  mutable DecodeLimits limits_{};
};

// One message the channel delivered.
struct ReceivedMessage {
  int source = 0;
  int slot = 0;  // first TDMA slot it occupied
  std::shared_ptr<const WireMessage> message;
};
std::shared_ptr<const WireMessage> make_wire_message(std::vector<uint8_t> bytes);

struct NodeFrameOutput {
  int node = 0;
  int frame = 0;
  NodeStatus status = NodeStatus::kBusy;
  bool transmit = false;
  std::vector<uint8_t> message;  // encoded BidMessage when transmit
  std::vector<int> bundle;       // ground truth for the environment
  std::vector<int> path;
  int rejected_messages = 0;  // deliveries this frame that failed to decode or apply
};

// The gate: when a round ends with something to send, whether to transmit it.
//  always     the ACBBA baseline: transmit whenever the protocol has something to say;
//  event      transmit only when the agent's own beliefs or bundle changed since its last send,
//             or when the staleness refresh is due (event-triggered baseline);
//  random:P   transmit with probability P;
//  policy     the learned gate (a GatePolicy), sampled or greedy;
//  full       always-transmit in the paper's sense: at the end of every round the agent transmits
//             everything it knows, whether or not the protocol has something new to say.
// What is not transmitted stays pending for the next round.
enum class GateKind { kAlways, kEvent, kRandom, kPolicy, kFull };

struct GateOptions {
  GateKind kind = GateKind::kAlways;
  double probability = 1.0;                  // random:P
  std::shared_ptr<const GatePolicy> policy;  // policy
  bool greedy = false;                       // policy: the more likely action instead of a draw
  bool record = false;                       // keep every decision (for training)
};

// "always" | "full" | "event" | "random:P" | "policy:FILE" (loads and validates FILE) |
// "policy:topic" (a policy gate without a policy yet: tacc_agent waits for the weights topic;
// an AgentNode must not be built with it until a policy is set).
Result<GateOptions> parse_gate(const std::string& spec);

// One gate decision, for the trainer.
struct GateDecision {
  int frame = 0;
  Observation observation = Observation::Zero();
  bool action = false;
  double log_prob = 0.0;  // of the action under the gate (0 for deterministic gates)
  int bytes = 0;          // what the agent put on the channel (0 when not transmitting)
};

struct AgentNodeOptions {
  AllocationOptions allocation;
  GateOptions gate;
};

class AgentNode {
 public:
  AgentNode(const Scenario& scenario, int id, uint64_t episode_seed,
            const AgentNodeOptions& options);

  int id() const { return agent_.id(); }
  // Frames must increase by one per call, starting at 1. `feedback` is the channel's report on
  // this node's medium access after the previous frame.
  NodeFrameOutput step(int frame, const std::vector<ReceivedMessage>& delivered,
                       const ChannelFeedback& feedback = {});
  // Recorded gate decisions (GateOptions::record), in frame order.
  const std::vector<GateDecision>& decisions() const { return decisions_; }
  const AllocationAgent& agent() const { return agent_; }
  int rounds() const { return round_; }

 private:
  int draw_compute_frames();
  bool gate(int frame, const ChannelFeedback& feedback, GateDecision* d);

  AllocationAgent agent_;
  DecodeLimits limits_;
  uint64_t seed_;
  int compute_min_;
  int compute_max_;
  int round_ = 0;
  int round_end_frame_ = 0;
  std::vector<BidMessage> inbox_;
  GateOptions gate_;
  std::optional<ObservationTracker> tracker_;  // only the policy gate observes
  std::vector<BidEntry> outgoing_;             // the policy gate's view of the message (reused)
  Rng gate_rng_;
  uint64_t revision_at_send_ = 0;
  int last_send_frame_ = 0;
  int refresh_rounds_ = 0;
  int rounds_since_send_ = 0;
  std::vector<GateDecision> decisions_;
};

// AllocationOptions for a scenario: ACBBA with the scenario's refresh setting.
AllocationOptions allocation_options_for(const Scenario& scenario);

}  // namespace tacc::agent
