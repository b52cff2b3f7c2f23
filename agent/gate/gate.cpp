#include "agent/gate/gate.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "agent/common/random_streams.hpp"
#include "agent/gate/bernoulli.hpp"

namespace tacc::agent {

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
  if (spec == "news") {
    g.kind = GateKind::kNews;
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
      "--gate: must be always, full, event, news, random:P or policy:FILE, got '" + spec + "'");
}

Gate::Gate(const GateOptions& options, const Scenario& scenario, int self, uint64_t episode_seed,
           int refresh_rounds)
    : o_(options),
      rng_(Rng::stream(episode_seed, {streams::kGate, static_cast<uint64_t>(self)})),
      refresh_rounds_(refresh_rounds),
      floor_rounds_(scenario.nodes.floor_rounds),
      slots_per_frame_(scenario.channel.slots_per_frame),
      mtu_bits_(scenario.channel.mtu_bits),
      num_agents_(scenario.num_agents()) {
  if (o_.kind == GateKind::kPolicy || o_.kind == GateKind::kExternal)
    tracker_.emplace(scenario.num_agents(), scenario.num_tasks(), self, scenario.episode_frames,
                     kObservationWindowFrames, o_.kind == GateKind::kPolicy && o_.policy ? o_.policy->feature_set()
                                                                  : o_.feature_set);
}

void Gate::on_delivered(const BidMessage& m, int frame, MessageDigest* digest) {
  if (tracker_) tracker_->on_message(m, frame, digest);
}

GateDecision Gate::decide(const AllocationAgent& agent, int frame,
                          const ChannelFeedback& feedback) {
  GateDecision d;
  d.frame = frame;
  switch (o_.kind) {
    case GateKind::kAlways:
    case GateKind::kFull: d.action = true; break;
    case GateKind::kEvent: {
      const bool changed = changed_since_send(agent);
      const bool refresh = refresh_rounds_ > 0 && rounds_since_send_ >= refresh_rounds_;
      d.action = changed || refresh;
      break;
    }
    case GateKind::kNews: d.action = changed_since_send(agent); break;
    case GateKind::kRandom:
      d.action = rng_.bernoulli(o_.probability);
      d.log_prob = std::log(d.action ? o_.probability : 1 - o_.probability);
      break;
    case GateKind::kExternal:
      throw std::logic_error("Gate::decide: an external gate decides through decide_external");
    case GateKind::kPolicy: {
      if (rule_sends(agent, frame, feedback)) return decide_by_rule(frame);
      d.observation = observe(agent, frame, feedback);
      const double p = o_.policy->transmit_probability(d.observation, inference_);
      d.action = bernoulli::draw(p, rng_, o_.greedy);
      d.log_prob = bernoulli::log_prob_of(p, d.action);
      break;
    }
  }
  apply_floor(d);
  return d;
}

Observation Gate::observe(const AllocationAgent& agent, int frame,
                          const ChannelFeedback& feedback) {
  agent.pending_entries(frame, &outgoing_);
  const SendState send{changed_since_send(agent), rounds_since_send_,
                       refresh_rounds_, held_rounds_, floor_rounds_};
  return tracker_->observe(agent, outgoing_, frame, feedback, send);
}

GateDecision Gate::decide_external(int frame, const Observation& observation, bool action) {
  GateDecision d;
  d.frame = frame;
  d.observation = observation;
  d.action = action;
  apply_floor(d);
  return d;
}

bool Gate::rule_sends(const AllocationAgent& agent, int frame, const ChannelFeedback& feedback) {
  const bool has_rule = o_.kind == GateKind::kPolicy     ? o_.policy->news_fits()
                        : o_.kind == GateKind::kExternal ? o_.news_fits
                                                         : false;
  return has_rule && news_fits(agent, frame, feedback);
}

GateDecision Gate::decide_by_rule(int frame) const {
  GateDecision d;
  d.frame = frame;
  d.action = d.news_fits = true;  // a send: the safety floor has nothing to add
  return d;
}

bool Gate::news_fits(const AllocationAgent& agent, int frame, const ChannelFeedback& feedback) {
  if (!changed_since_send(agent)) return false;
  agent.pending_entries(frame, &outgoing_);
  const Protocol protocol = agent.protocol();
  const size_t bytes = encoded_size(protocol, outgoing_.size(),
                                    protocol == Protocol::kCbba ? num_agents_ : 0);
  const long need = static_cast<long>((8 * bytes + mtu_bits_ - 1) / mtu_bits_);
  // The share is k / slots rounded to float: rounding recovers k.
  const long free_slots =
      slots_per_frame_ - std::lround(feedback.slot_occupancy * slots_per_frame_);
  return free_slots >= std::max(1L, need);
}

void Gate::apply_floor(GateDecision& d) {
  if (d.action) return;
  if (floor_rounds_ > 0 && held_rounds_ >= floor_rounds_)
    d.forced = true;
  else
    ++held_rounds_;
}

void Gate::on_sent(const AllocationAgent& agent, int frame) {
  revision_at_send_ = agent.revision();
  rounds_since_send_ = 0;
  held_rounds_ = 0;
  if (tracker_) tracker_->on_sent(agent, frame);
}

}  // namespace tacc::agent
