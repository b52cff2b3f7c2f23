#include "agent/node/agent_node.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "agent/common/random.hpp"

namespace tacc::agent {

const char* to_string(NodeStatus s) {
  switch (s) {
    case NodeStatus::kBusy: return "busy";
    case NodeStatus::kDecided: return "decided";
    case NodeStatus::kDown: return "down";
  }
  return "?";
}

namespace {
constexpr uint64_t kComputeKey = 0xC0FFEE;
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
      gate_(options.gate),
      gate_rng_(Rng::stream(episode_seed, {0x6A7E, static_cast<uint64_t>(id)})),
      refresh_rounds_(options.allocation.refresh_period_steps) {
  if (gate_.kind == GateKind::kPolicy && !gate_.policy)
    throw std::invalid_argument("AgentNode: a policy gate needs a policy");
  if (gate_.kind == GateKind::kPolicy)
    tracker_.emplace(scenario.num_agents(), scenario.num_tasks(), id, scenario.episode_frames);
  round_end_frame_ = draw_compute_frames();  // the first round starts at frame 1
}

int AgentNode::draw_compute_frames() {
  Rng rng = Rng::stream(
      seed_, {kComputeKey, static_cast<uint64_t>(agent_.id()), static_cast<uint64_t>(round_)});
  const int span = compute_max_ - compute_min_ + 1;
  return compute_min_ + static_cast<int>(rng.below(static_cast<uint64_t>(span)));
}

Result<GateOptions> parse_gate(const std::string& spec) {
  GateOptions g;
  if (spec == "always") return g;
  if (spec == "full") {
    g.kind = GateKind::kFull;
    return g;
  }
  if (spec == "event") {
    g.kind = GateKind::kEvent;
    return g;
  }
  if (spec.rfind("random:", 0) == 0) {
    char* end = nullptr;
    const double p = std::strtod(spec.c_str() + 7, &end);
    if (end == spec.c_str() + 7 || *end != '\0' || !(p >= 0 && p <= 1))
      return Error::invalid_argument("--gate: random:P needs 0 <= P <= 1, got '" + spec + "'");
    g.kind = GateKind::kRandom;
    g.probability = p;
    return g;
  }
  if (spec == "policy:topic") {  // the weights arrive on the trainer's topic (tacc_agent)
    g.kind = GateKind::kPolicy;
    return g;
  }
  if (spec.rfind("policy:", 0) == 0) {
    auto p = GatePolicy::load(spec.substr(7));
    if (!p) return p.error().with_context("--gate");
    g.kind = GateKind::kPolicy;
    g.policy = std::make_shared<const GatePolicy>(std::move(*p));
    return g;
  }
  return Error::invalid_argument(
      "--gate: must be always, full, event, random:P or policy:FILE, got '" + spec + "'");
}

bool AgentNode::gate(int frame, const ChannelFeedback& feedback, GateDecision* d) {
  d->frame = frame;
  switch (gate_.kind) {
    case GateKind::kAlways:
    case GateKind::kFull: return d->action = true;
    case GateKind::kEvent: {
      const bool changed = agent_.revision() != revision_at_send_;
      const bool refresh = refresh_rounds_ > 0 && rounds_since_send_ >= refresh_rounds_;
      return d->action = changed || refresh;
    }
    case GateKind::kRandom:
      d->action = gate_rng_.bernoulli(gate_.probability);
      d->log_prob = std::log(d->action ? gate_.probability : 1 - gate_.probability);
      return d->action;
    case GateKind::kPolicy: {
      agent_.pending_entries(frame, &outgoing_);
      const SendState send{agent_.revision() != revision_at_send_, rounds_since_send_,
                           refresh_rounds_};
      d->observation = tracker_->observe(agent_, outgoing_, frame, feedback, send);
      const double p = gate_.policy->transmit_probability(d->observation);
      d->action = gate_.greedy ? p >= 0.5 : gate_rng_.uniform() < p;
      d->log_prob = std::log(std::max(d->action ? p : 1 - p, 1e-300));
      return d->action;
    }
  }
  return false;
}

NodeFrameOutput AgentNode::step(int frame, const std::vector<ReceivedMessage>& delivered,
                                const ChannelFeedback& feedback) {
  NodeFrameOutput out;
  out.node = agent_.id();
  out.frame = frame;
  for (const ReceivedMessage& m : delivered) {
    if (!m.message) {
      ++out.rejected_messages;
      continue;
    }
    const Result<BidMessage>& msg = m.message->decoded(limits_);
    if (!msg || msg->sender != m.source) {
      ++out.rejected_messages;  // undecodable, or claims another sender than the channel saw
      continue;
    }
    inbox_.push_back(*msg);
    if (tracker_) tracker_->on_message(*msg, frame);
  }
  if (frame >= round_end_frame_) {
    // The agent's round counts as one ACBBA step; its timestamps are frame numbers.
    for (const BidMessage& m : inbox_)
      if (!agent_.receive(m, frame)) ++out.rejected_messages;
    inbox_.clear();
    agent_.compute(frame);
    out.status = NodeStatus::kDecided;
    ++rounds_since_send_;
    const bool full = gate_.kind == GateKind::kFull;
    if (full || agent_.wants_to_send(frame)) {
      GateDecision d;
      if (gate(frame, feedback, &d)) {
        if (auto msg = agent_.outgoing(frame, full)) {
          out.transmit = true;
          out.message = encode(*msg);
          d.bytes = static_cast<int>(out.message.size());
          revision_at_send_ = agent_.revision();
          rounds_since_send_ = 0;
          if (tracker_) tracker_->on_sent(agent_, frame);
        }
      }
      if (gate_.record) decisions_.push_back(d);
    }
    ++round_;
    round_end_frame_ = frame + draw_compute_frames();
  }
  out.bundle = agent_.bundle().tasks;
  out.path = agent_.bundle().path;
  return out;
}

}  // namespace tacc::agent
