// The communication gate of one UAV: when a computation round ends with something to send,
// whether to transmit it. Its kinds, their options and their command-line spelling, the record of
// one decision, and the per-node decision maker that an AgentNode (agent/node/agent_node.hpp)
// consults at the end of every round.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agent/allocation/allocation_agent.hpp"
#include "agent/common/random.hpp"
#include "agent/common/status.hpp"
#include "agent/gate/features.hpp"
#include "agent/gate/gate_policy.hpp"
#include "agent/gate/observation.hpp"
#include "agent/scenario/scenario.hpp"

namespace tacc::agent {

// The gate's kinds:
//  always     the ACBBA baseline: transmit whenever the protocol has something to say;
//  event      transmit only when the agent's own beliefs or bundle changed since its last send,
//             or when the staleness refresh is due (event-triggered baseline);
//  news       transmit iff the agent's beliefs changed since its last send: the event gate without
//             its staleness refresh, which the safety floor then sends once the gate has held it
//             K rounds (a hand-made rule, and about what the learned gates do where the channel
//             has room: README, "The news gate");
//  random:P   transmit with probability P;
//  policy     the learned gate (a GatePolicy, one network or an ensemble), sampled or greedy;
//             a policy with the news-fits rule (GatePolicy::news_fits) transmits without
//             consulting its network when the agent's beliefs changed since its last send and
//             the last frame left at least as many free slots as the message needs
//             (ceil(8 x bytes / MTU)): news the channel had room for goes out at once, and the
//             network decides only what the channel may not have room for (README, "The
//             news-fits rule");
//  full       always-transmit in the paper's sense: at the end of every round the agent transmits
//             everything it knows, whether or not the protocol has something new to say;
//  external   decided outside the node (the Python environment, trainer/env/stepped.hpp): the
//             node observes as the policy gate does and takes the action it is given
//             (AgentNode::begin_frame / finish_frame). No command-line spelling.
// What is not transmitted stays pending for the next round.
//
// The safety floor, part of the protocol and the same for every gate: when the protocol has had
// something to send (pending entries or a due staleness refresh) at the end of
// `nodes.floor_rounds` (K) rounds in a row and the gate held it back every time, the node sends
// it at the end of the next such round whatever the gate says. A disagreement the agent knows of
// (an entry the consensus rules marked for rebroadcast) or an unanswered silence (the refresh)
// therefore never stands for more than K + 1 rounds; the message is an ordinary one and counts
// as overhead. No gate option switches it off; a scenario can (K = 0) to reproduce runs without
// it. `always` and `full` never hold anything back, and `event` holds for fewer than its refresh
// period (10 rounds), so with K >= 10 it never fires for them; `news` holds every refresh, so
// for it the floor sends every one. K's default (20) was chosen by
// measurement (README, "The safety floor").
enum class GateKind { kAlways, kEvent, kNews, kRandom, kPolicy, kFull, kExternal };

struct GateOptions {
  GateKind kind = GateKind::kAlways;
  double probability = 1.0;                  // random:P
  std::shared_ptr<const GatePolicy> policy;  // policy (shared read-only, by any threads)
  bool greedy = false;                       // policy: the more likely action instead of a draw
  bool record = false;                       // keep every decision (for training)
  // external: the feature set the node observes (a policy gate observes its policy's set)
  FeatureSet feature_set = kLatestFeatureSet;
  // external: the news-fits rule, as a policy file with it has it (a policy gate takes it from
  // its file): news that fits is sent by the node, and only the other decisions are asked for.
  bool news_fits = false;
};

// "always" | "full" | "event" | "news" | "random:P" | "policy:FILE" (loads and validates FILE) |
// "policy:topic" (a policy gate without a policy yet: tacc_agent waits for the weights topic;
// an AgentNode must not be built with it until a policy is set). Errors: invalid_argument for a
// bad spec or P outside [0, 1]; GatePolicy::load's not_found or corruption for FILE, with the
// context "--gate".
Result<GateOptions> parse_gate(const std::string& spec);

// One gate decision, for the trainer.
struct GateDecision {
  int frame = 0;
  Observation observation = Observation::Zero();
  bool action = false;
  double log_prob = 0.0;  // of the action under the gate (0 for deterministic gates)
  int bytes = 0;          // what the agent put on the channel (0 when not transmitting)
  // The safety floor sent what the gate held back: `action` and `log_prob` stay the gate's own
  // choice (false) and `bytes` is the floor's message, so a learner pays for holding back.
  bool forced = false;
  // The news-fits rule sent it (`action` true, no observation, log_prob 0): not a decision of
  // the network. Recorded like the others, so that a score counts its bytes; the trainer never
  // trains a policy that has the rule (it only marks a delivered file with it).
  bool news_fits = false;
};

// The gate of one node: what its kind needs to decide (the policy gate's observation tracker and
// inference workspace, the event gate's record of the last send, the draws' random stream, keyed
// by (episode seed, node)). Told what the node receives and sends, it decides at the end of a
// round. Thread-compatible; the policy it shares is only read.
class Gate {
 public:
  // A policy gate needs options.policy (AgentNode checks). `refresh_rounds`: the staleness
  // refresh period in computation rounds (0: none). The safety floor's K is the scenario's
  // nodes.floor_rounds.
  Gate(const GateOptions& options, const Scenario& scenario, int self, uint64_t episode_seed,
       int refresh_rounds);

  const GateOptions& options() const { return o_; }
  // The full gate sends everything the agent knows at the end of every round.
  bool sends_everything() const { return o_.kind == GateKind::kFull; }

  // A decoded message from m.sender, delivered at `frame` (frames never decrease); `digest`: the
  // message's digest shared by its receivers (observation.hpp; null: none).
  void on_delivered(const BidMessage& m, int frame, MessageDigest* digest = nullptr);
  // A computation round ended (before its decision, if any).
  void on_round_end() { ++rounds_since_send_; }
  // Whether the agent transmits what it has at the end of its round at `frame` (called only when
  // the protocol has something to send): the gate's choice, or `forced` by the safety floor;
  // `feedback` is the channel's report on the node's medium access after the previous frame.
  // bytes stays 0.
  GateDecision decide(const AllocationAgent& agent, int frame, const ChannelFeedback& feedback);
  // The external gate's two halves of decide(): the observation of the decision about to be
  // taken (call once per decision), then the decision with the action taken outside, the safety
  // floor applied as decide() applies it. log_prob stays 0 (the caller knows its own).
  Observation observe(const AllocationAgent& agent, int frame, const ChannelFeedback& feedback);
  GateDecision decide_external(int frame, const Observation& observation, bool action);
  // The news-fits rule, where this gate has it (a policy file's, or GateOptions::news_fits for
  // an external gate): whether it sends this decision without asking the policy. Then
  // decide_by_rule() is the decision (recorded with news_fits set).
  bool rule_sends(const AllocationAgent& agent, int frame, const ChannelFeedback& feedback);
  GateDecision decide_by_rule(int frame) const;
  // Whether the decision transmits (the gate's action or the floor).
  static bool transmits(const GateDecision& d) { return d.action || d.forced; }
  // The agent transmitted at `frame`, with the beliefs it has now.
  void on_sent(const AllocationAgent& agent, int frame);

 private:
  // Whether the agent's beliefs or bundle changed since its last send (the event and news gates'
  // rule, the observation's changed_since_send).
  bool changed_since_send(const AllocationAgent& agent) const {
    return agent.revision() != revision_at_send_;
  }
  // The news-fits rule: whether the agent has news and the last frame's free slots would have
  // carried its message.
  bool news_fits(const AllocationAgent& agent, int frame, const ChannelFeedback& feedback);
  // The safety floor on a decision whose action is set.
  void apply_floor(GateDecision& d);

  GateOptions o_;
  std::optional<ObservationTracker> tracker_;  // only the policy gate observes
  std::vector<BidEntry> outgoing_;             // the policy gate's view of the message (reused)
  GatePolicy::Workspace inference_;            // the policy gate's scratch
  Rng rng_;
  uint64_t revision_at_send_ = 0;
  int refresh_rounds_ = 0;
  int rounds_since_send_ = 0;
  int floor_rounds_ = 0;  // K of the safety floor (0: off)
  // The news-fits rule's view of the channel and the message size.
  int slots_per_frame_ = 0;
  int mtu_bits_ = 0;
  int num_agents_ = 0;
  int held_rounds_ = 0;   // rounds in a row the gate held back what the protocol had to send
};

}  // namespace tacc::agent
