#include "agent/node/agent_node.hpp"

#include <algorithm>
#include <span>
#include <stdexcept>

#include "agent/common/random.hpp"
#include "agent/common/random_streams.hpp"

namespace tacc::agent {

const char* to_string(NodeStatus s) {
  switch (s) {
    case NodeStatus::kBusy: return "busy";
    case NodeStatus::kDecided: return "decided";
    case NodeStatus::kDown: return "down";
  }
  return "?";
}

const Result<BidMessage>& WireMessage::decoded(const DecodeLimits& limits) const {
  if (!decoded_ || limits_.num_agents != limits.num_agents ||
      limits_.num_tasks != limits.num_tasks) {
    decoded_ = decode(bytes_, limits);
    limits_ = limits;
  }
  return *decoded_;
}

std::shared_ptr<const WireMessage> make_wire_message(std::vector<uint8_t> bytes) {
  return std::make_shared<const WireMessage>(std::move(bytes));
}

AllocationOptions allocation_options_for(const Scenario& s) {
  AllocationOptions o;
  o.protocol = Protocol::kAcbba;
  o.refresh_period_steps = s.nodes.refresh_rounds;
  return o;
}

AgentNode::AgentNode(const Scenario& scenario, int id, uint64_t episode_seed,
                     const AgentNodeOptions& options)
    : agent_(scenario, id, options.allocation),
      limits_{scenario.num_agents(), scenario.num_tasks()},
      seed_(episode_seed),
      compute_min_(scenario.nodes.compute_frames_min),
      compute_max_(scenario.nodes.compute_frames_max),
      gate_(options.gate, scenario, id, episode_seed, options.allocation.refresh_period_steps) {
  if (options.gate.kind == GateKind::kPolicy && !options.gate.policy)
    throw std::invalid_argument("AgentNode: a policy gate needs a policy");
  round_end_frame_ = draw_compute_frames();  // the first round starts at frame 1
}

AgentNode::AgentNode(const AgentNode& o, Speculative)
    : agent_(o.agent_),
      limits_(o.limits_),
      seed_(o.seed_),
      compute_min_(o.compute_min_),
      compute_max_(o.compute_max_),
      round_(o.round_),
      round_end_frame_(o.round_end_frame_),
      inbox_(o.inbox_),
      gate_(o.gate_),
      gate_consultations_(o.gate_consultations_) {}

Lookahead AgentNode::lookahead(int frame, int last_frame, size_t max_round_ends) const {
  Lookahead la;
  const int last = std::max(last_frame, frame + 1);
  // Busy until the current round ends; a round with deliveries to merge acts at its end.
  if (round_end_frame_ >= last || !inbox_.empty()) {
    la.next_act_frame = std::min(round_end_frame_, last);
    return la;
  }
  static const std::vector<ReceivedMessage> kNone;
  const std::vector<int>& bundle = agent_.bundle().tasks;
  const std::vector<int>& path = agent_.bundle().path;
  AgentNode sim(*this, Speculative{});
  while (true) {
    const int r = sim.round_end_frame_;
    if (r >= last || la.idle_round_ends.size() >= max_round_ends) {
      la.next_act_frame = std::min(r, last);
      return la;
    }
    const uint64_t asked = sim.gate_consultations_;
    // Busy frames before r change nothing without deliveries: step straight to the round end.
    const NodeFrameOutput out = sim.step(r, kNone);
    if (sim.gate_consultations_ != asked || out.transmit || out.rejected_messages != 0 ||
        out.bundle != bundle || out.path != path) {
      la.next_act_frame = r;
      return la;
    }
    la.idle_round_ends.push_back(r);
  }
}

int AgentNode::draw_compute_frames() {
  Rng rng = Rng::stream(seed_, {streams::kComputeFrames, static_cast<uint64_t>(agent_.id()),
                                static_cast<uint64_t>(round_)});
  const int span = compute_max_ - compute_min_ + 1;
  return compute_min_ + static_cast<int>(rng.below(static_cast<uint64_t>(span)));
}

NodeFrameOutput AgentNode::step(int frame, const std::vector<ReceivedMessage>& delivered,
                                const ChannelFeedback& feedback) {
  begin_frame(frame, delivered, feedback);
  return finish_frame();
}

void AgentNode::step(int frame, const std::vector<ReceivedMessage>& delivered,
                     const ChannelFeedback& feedback, NodeFrameOutput* out) {
  begin_frame(frame, delivered, feedback);
  finish_frame(false, out);
}

void AgentNode::step_taking(int frame, std::vector<ReceivedMessage>& delivered,
                            const ChannelFeedback& feedback, NodeFrameOutput* out) {
  begin_frame_taking(frame, delivered, feedback);
  finish_frame(false, out);
}

bool AgentNode::begin_frame(int frame, const std::vector<ReceivedMessage>& delivered,
                            const ChannelFeedback& feedback) {
  // Without `take` nothing is written through the pointer.
  return begin(frame, const_cast<ReceivedMessage*>(delivered.data()), delivered.size(), feedback,
               false);
}

bool AgentNode::begin_frame_taking(int frame, std::vector<ReceivedMessage>& delivered,
                                   const ChannelFeedback& feedback) {
  return begin(frame, delivered.data(), delivered.size(), feedback, true);
}

bool AgentNode::begin(int frame, ReceivedMessage* delivered, size_t n,
                      const ChannelFeedback& feedback, bool take) {
  // A fresh output, its vectors' memory kept.
  out_.reset(agent_.id(), frame);
  feedback_ = feedback;
  round_ended_ = pending_ = by_rule_ = false;
  for (ReceivedMessage& m : std::span(delivered, n)) {
    if (!m.message) {
      ++out_.rejected_messages;
      continue;
    }
    const Result<BidMessage>& msg = m.message->decoded(limits_);
    if (!msg || msg->sender != m.source) {
      ++out_.rejected_messages;  // undecodable, or claims another sender than the channel saw
      continue;
    }
    gate_.on_delivered(*msg, frame, &m.message->digest());
    if (take)
      inbox_.push_back(std::move(m.message));
    else
      inbox_.push_back(m.message);
  }
  if (frame >= round_end_frame_) {
    // The agent's round counts as one ACBBA step; its timestamps are frame numbers.
    for (const auto& m : inbox_)
      if (!agent_.receive_encoded(*m->decoded(limits_), m->bytes(), frame))
        ++out_.rejected_messages;
    inbox_.clear();
    agent_.compute(frame);
    out_.status = NodeStatus::kDecided;
    gate_.on_round_end();
    round_ended_ = true;
    pending_ = gate_.sends_everything() || agent_.wants_to_send(frame);
    const bool external = pending_ && gate_.options().kind == GateKind::kExternal;
    // An external gate with the news-fits rule sends news that fits without asking.
    by_rule_ = external && gate_.rule_sends(agent_, frame, feedback_);
    if (external && !by_rule_) pending_observation_ = gate_.observe(agent_, frame, feedback_);
  }
  return pending_ && gate_.options().kind == GateKind::kExternal && !by_rule_;
}

NodeFrameOutput AgentNode::finish_frame(bool action) {
  finish(action);
  return std::move(out_);
}

void AgentNode::finish_frame(bool action, NodeFrameOutput* out) {
  finish(action);
  std::swap(*out, out_);
}

void AgentNode::finish(bool action) {
  const int frame = out_.frame;
  if (round_ended_) {
    if (pending_) {
      ++gate_consultations_;
      const bool full = gate_.sends_everything();
      GateDecision d = gate_.options().kind != GateKind::kExternal
                           ? gate_.decide(agent_, frame, feedback_)
                       : by_rule_ ? gate_.decide_by_rule(frame)
                                  : gate_.decide_external(frame, pending_observation_, action);
      if (Gate::transmits(d)) {
        if (agent_.outgoing(frame, full, &outgoing_)) {
          out_.transmit = true;
          encode(outgoing_, &out_.message);
          d.bytes = static_cast<int>(out_.message.size());
          gate_.on_sent(agent_, frame);
        }
      }
      if (gate_.options().record) decisions_.push_back(d);
    }
    ++round_;
    round_end_frame_ = frame + draw_compute_frames();
  }
  out_.bundle.assign(agent_.bundle().tasks.begin(), agent_.bundle().tasks.end());
  out_.path.assign(agent_.bundle().path.begin(), agent_.bundle().path.end());
}

}  // namespace tacc::agent
