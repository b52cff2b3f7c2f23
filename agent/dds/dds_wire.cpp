#include "agent/dds/dds_wire.hpp"

#include <algorithm>
#include <cmath>

namespace tacc::agent {

Status to_wire(const NodeFrameOutput& out, uint64_t run_id, uint32_t episode, dds::Uplink* s) {
  if (out.message.size() > kMaxWireMessageBytes)
    return Error::corruption("message of " + std::to_string(out.message.size()) +
                             " bytes exceeds the wire bound");
  s->node(static_cast<uint16_t>(out.node));
  s->run_id(run_id);
  s->episode(episode);
  s->frame(static_cast<uint32_t>(out.frame));
  s->status(static_cast<uint8_t>(out.status));
  s->transmit(out.transmit);
  s->message().assign(out.message.begin(), out.message.end());
  s->bundle().assign(out.bundle.begin(), out.bundle.end());
  s->path().assign(out.path.begin(), out.path.end());
  s->rejected_messages(static_cast<uint16_t>(std::min(out.rejected_messages, 65535)));
  return {};
}

NodeFrameOutput from_wire(const dds::Uplink& s) {
  NodeFrameOutput out;
  out.node = s.node();
  out.frame = static_cast<int>(s.frame());
  out.status = s.status() <= 2 ? static_cast<NodeStatus>(s.status()) : NodeStatus::kBusy;
  out.transmit = s.transmit();
  out.message.assign(s.message().begin(), s.message().end());
  out.bundle.assign(s.bundle().begin(), s.bundle().end());
  out.path.assign(s.path().begin(), s.path().end());
  out.rejected_messages = s.rejected_messages();
  return out;
}

void to_wire(const Lookahead& claim, dds::Uplink* s) {
  s->next_act_frame(static_cast<uint32_t>(claim.next_act_frame));
  s->idle_round_ends().clear();
  for (int r : claim.idle_round_ends) {
    if (s->idle_round_ends().size() >= kMaxLookaheadRounds) {
      s->next_act_frame(static_cast<uint32_t>(r));
      break;
    }
    s->idle_round_ends().push_back(static_cast<uint32_t>(r));
  }
}

Result<Lookahead> claim_from_wire(const dds::Uplink& s, int frames) {
  const int64_t frame = s.frame();
  const int64_t next = s.next_act_frame();
  const int64_t last = std::max<int64_t>(frames, frame + 1);
  if (next <= frame)
    return Error::corruption("lookahead claim goes backwards: next act frame " +
                             std::to_string(next) + " is not after frame " + std::to_string(frame));
  if (next > last)
    return Error::corruption("lookahead claim beyond the episode: next act frame " +
                             std::to_string(next) + " > " + std::to_string(last));
  Lookahead out;
  out.next_act_frame = static_cast<int>(next);
  int64_t previous = frame;
  for (uint32_t r : s.idle_round_ends()) {
    if (r <= previous || r >= next)
      return Error::corruption("lookahead claim: idle round end " + std::to_string(r) +
                               " not increasing inside (" + std::to_string(frame) + ", " +
                               std::to_string(next) + ")");
    out.idle_round_ends.push_back(static_cast<int>(r));
    previous = r;
  }
  return out;
}

ChannelFeedback feedback_from_wire(const dds::Downlink& s) {
  ChannelFeedback f;
  f.queue_length = s.queue_length();
  f.queue_capacity = s.queue_capacity();
  f.slot_occupancy = std::isfinite(s.slot_occupancy()) ? s.slot_occupancy() : 0.0;
  f.last_delivered = s.last_delivered();
  f.reception_share = std::isfinite(s.reception_share()) ? s.reception_share() : 1.0;
  return f;
}

Status to_wire(const std::vector<ReceivedMessage>& deliveries, const ChannelFeedback& feedback,
               int node, int frame, uint64_t run_id, uint32_t episode, dds::Downlink* s) {
  s->queue_length(static_cast<uint16_t>(std::min(feedback.queue_length, 65535)));
  s->queue_capacity(static_cast<uint16_t>(std::min(feedback.queue_capacity, 65535)));
  s->slot_occupancy(static_cast<float>(feedback.slot_occupancy));
  s->last_delivered(feedback.last_delivered);
  s->reception_share(static_cast<float>(feedback.reception_share));
  s->node(static_cast<uint16_t>(node));
  s->run_id(run_id);
  s->episode(episode);
  s->frame(static_cast<uint32_t>(frame));
  s->deliveries().clear();
  s->payload().clear();
  for (const ReceivedMessage& m : deliveries) {
    if (!m.message) continue;
    const auto& bytes = m.message->bytes();
    if (s->payload().size() + bytes.size() > kMaxWireMessageBytes ||
        s->deliveries().size() >= kMaxDeliveriesPerFrame)
      return Error::corruption("frame's deliveries exceed the wire bound");
    dds::DeliveryHeader h;
    h.source(static_cast<uint16_t>(m.source));
    h.slot(static_cast<uint16_t>(m.slot));
    h.offset(static_cast<uint32_t>(s->payload().size()));
    h.length(static_cast<uint32_t>(bytes.size()));
    s->deliveries().push_back(h);
    s->payload().insert(s->payload().end(), bytes.begin(), bytes.end());
  }
  return {};
}

Result<std::vector<ReceivedMessage>> from_wire(const dds::Downlink& s) {
  std::vector<ReceivedMessage> out;
  const auto& p = s.payload();
  for (const auto& h : s.deliveries()) {
    if (static_cast<uint64_t>(h.offset()) + h.length() > p.size())
      return Error::corruption("downlink delivery outside its payload");
    out.push_back({h.source(), h.slot(),
                   make_wire_message(std::vector<uint8_t>(p.begin() + h.offset(),
                                                          p.begin() + h.offset() + h.length()))});
  }
  return out;
}

void to_wire(const GateDecision& d, int node, uint32_t episode, uint64_t policy_version,
             dds::Experience* s) {
  s->node(static_cast<uint16_t>(node));
  s->episode(episode);
  s->kind(kExperienceDecision);
  s->frame(static_cast<uint32_t>(d.frame));
  s->observation().assign(d.observation.data(), d.observation.data() + kObservationSize);
  s->action(d.action);
  s->log_prob(d.log_prob);
  s->bytes(static_cast<uint32_t>(std::max(d.bytes, 0)));
  s->policy_version(policy_version);
  s->decisions(0);
}

Result<GateDecision> decision_from_wire(const dds::Experience& s) {
  if (s.kind() != kExperienceDecision)
    return Error::corruption("experience kind " + std::to_string(s.kind()) + " is not a decision");
  if (s.observation().size() != static_cast<size_t>(kObservationSize))
    return Error::corruption("observation has " + std::to_string(s.observation().size()) +
                             " features, expected " + std::to_string(kObservationSize));
  GateDecision d;
  for (int i = 0; i < kObservationSize; ++i) {
    const double x = s.observation()[i];
    if (!std::isfinite(x) || x < 0.0 || x > 1.0)
      return Error::corruption("observation feature " + std::to_string(i) + " is " +
                               std::to_string(x) + ", outside [0, 1]");
    d.observation(i) = x;
  }
  if (!std::isfinite(s.log_prob()) || s.log_prob() > 0.0)
    return Error::corruption("log-probability " + std::to_string(s.log_prob()) + " is not <= 0");
  // A held-back decision can carry bytes: the safety floor sent it (GateDecision::forced).
  if (s.bytes() > kMaxWireMessageBytes)
    return Error::corruption("cost of " + std::to_string(s.bytes()) +
                             " bytes exceeds the wire bound");
  if (s.frame() < 1 || s.frame() > 10'000'000)
    return Error::corruption("frame " + std::to_string(s.frame()) + " out of range");
  d.frame = static_cast<int>(s.frame());
  d.action = s.action();
  d.log_prob = s.log_prob();
  d.bytes = static_cast<int>(s.bytes());
  return d;
}

}  // namespace tacc::agent
