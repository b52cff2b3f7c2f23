// A UAV on the frame clock: the allocation agent plus its computation time and its transmit
// decision. The same object runs as a virtual node inside the channel emulator and inside the
// tacc_agent process, so a run is the same whichever hosts it.
//
// Each frame f the node gets what the channel delivered to it during frame f - 1 and answers
// with its Uplink for f. A computation round takes c frames, drawn per round from
// [compute_frames_min, compute_frames_max] with a stream keyed by (episode seed, node, round);
// during a round the node answers busy and buffers deliveries; when the round ends it merges
// everything buffered (in delivery order), rebuilds its bundle, asks its gate (agent/gate/gate.hpp,
// which also declares GateOptions, parse_gate and GateDecision) whether to transmit and starts the
// next round. Thread-compatible.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "agent/allocation/allocation_agent.hpp"
#include "agent/gate/gate.hpp"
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
  // What the receivers' observation trackers note about it, for each other (observation.hpp).
  MessageDigest& digest() const { return digest_; }

 private:
  std::vector<uint8_t> bytes_;
  mutable std::optional<Result<BidMessage>> decoded_;
  mutable MessageDigest digest_;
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

  // A fresh output for `frame` that keeps the vectors' memory (hosts recycle last frame's
  // uplinks): every field a new member must be reset here too.
  void reset(int node_id, int frame_number) {
    node = node_id;
    frame = frame_number;
    status = NodeStatus::kBusy;
    transmit = false;
    message.clear();
    bundle.clear();
    path.clear();
    rejected_messages = 0;
  }
};

// What a node's next uplinks are if nothing is delivered to it (AgentNode::lookahead): busy with
// its current bundle and path, except at `idle_round_ends`, where a round ends with nothing to
// merge, nothing for the gate to decide and the same bundle (decided, no transmission), up to
// `next_act_frame`, the first frame whose uplink depends on more than that.
struct Lookahead {
  int next_act_frame = 0;
  std::vector<int> idle_round_ends;  // increasing, inside (frame, next_act_frame)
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
  // The same into *out (overwritten), which lends its vectors' memory to the node's next frame:
  // a host that passes the same outputs frame after frame allocates nothing for them.
  void step(int frame, const std::vector<ReceivedMessage>& delivered,
            const ChannelFeedback& feedback, NodeFrameOutput* out);
  // step() and begin_frame() that take the deliveries' messages instead of sharing them: each
  // one the node keeps is moved into its inbox (left null in `delivered`). The same frame,
  // without a reference count's increment and decrement per delivery.
  void step_taking(int frame, std::vector<ReceivedMessage>& delivered,
                   const ChannelFeedback& feedback, NodeFrameOutput* out);
  bool begin_frame_taking(int frame, std::vector<ReceivedMessage>& delivered,
                          const ChannelFeedback& feedback);
  // After step(frame): the node's lookahead (see Lookahead), with next_act_frame at most
  // `last_frame` (at least frame + 1) and at most `max_round_ends` idle round ends. Exact: it
  // steps a copy of the node with no deliveries, so the uplinks it implies are the ones step()
  // will return. Busy frames ignore their feedback and idle round ends never consult the gate,
  // so no feedback the channel could send changes them.
  Lookahead lookahead(int frame, int last_frame, size_t max_round_ends) const;
  // step() in two halves, for a gate decided outside the node (GateKind::kExternal; step() is
  // begin_frame() then finish_frame() with the node's own gate). begin_frame() takes the
  // frame's deliveries and, when a round ends, merges and computes; it returns whether the gate
  // must decide this frame (then pending_observation() is the decision's observation).
  // finish_frame() completes the frame: an external gate takes `action` (ignored when nothing is
  // pending), any other gate decides itself. Calls alternate, starting with begin_frame().
  bool begin_frame(int frame, const std::vector<ReceivedMessage>& delivered,
                   const ChannelFeedback& feedback = {});
  const Observation& pending_observation() const { return pending_observation_; }
  NodeFrameOutput finish_frame(bool action = false);
  void finish_frame(bool action, NodeFrameOutput* out);  // into *out, as step() above
  // Recorded gate decisions (GateOptions::record), in frame order.
  const std::vector<GateDecision>& decisions() const { return decisions_; }
  const AllocationAgent& agent() const { return agent_; }
  int rounds() const { return round_; }

 private:
  int draw_compute_frames();
  void finish(bool action);  // finish_frame() into out_
  // begin_frame() over n deliveries; with `take`, the kept messages are moved out of them.
  bool begin(int frame, ReceivedMessage* delivered, size_t n, const ChannelFeedback& feedback,
             bool take);
  // A copy for lookahead(): everything but the recorded decisions.
  struct Speculative {};
  AgentNode(const AgentNode& other, Speculative);

  AllocationAgent agent_;
  DecodeLimits limits_;
  uint64_t seed_;
  int compute_min_;
  int compute_max_;
  int round_ = 0;
  int round_end_frame_ = 0;
  // The deliveries of the round, merged at its end: shared with the other receivers, each
  // decoded once (WireMessage::decoded with limits_), never copied.
  std::vector<std::shared_ptr<const WireMessage>> inbox_;
  Gate gate_;
  std::vector<GateDecision> decisions_;
  uint64_t gate_consultations_ = 0;  // round ends at which the gate was asked (or full sent)
  // Between begin_frame() and finish_frame().
  NodeFrameOutput out_;
  BidMessage outgoing_;  // the message of a transmission, kept for its memory
  ChannelFeedback feedback_;
  bool round_ended_ = false;
  bool pending_ = false;
  Observation pending_observation_ = Observation::Zero();
  bool by_rule_ = false;  // the pending decision is the news-fits rule's (an external gate)
};

// AllocationOptions for a scenario: ACBBA with the scenario's refresh setting.
AllocationOptions allocation_options_for(const Scenario& scenario);

}  // namespace tacc::agent
