#include "channel_emulator/engine/frame_engine.hpp"

#include <algorithm>
#include <cstdio>

#include "agent/common/log.hpp"

namespace tacc::channel {

FrameEngine::FrameEngine(const agent::Scenario& s, const EngineOptions& o,
                         std::vector<std::unique_ptr<NodeHost>> hosts)
    : scenario_(s),
      options_(o),
      hosts_(std::move(hosts)),
      tdma_(s.num_agents(),
            {s.channel.slots_per_frame, s.channel.mtu_bits, s.channel.queue_capacity}),
      link_(s, o.seed, o.episode),
      frames_(o.frames > 0 ? o.frames : s.episode_frames),
      down_(s.num_agents(), false),
      consecutive_misses_(s.num_agents(), 0),
      next_downlinks_(s.num_agents()),
      heard_at_(static_cast<size_t>(s.num_agents()) * s.num_agents(), 0),
      neighbour_grants_(s.num_agents(), 0.0),
      neighbour_received_(s.num_agents(), 0.0),
      queued_(s.num_agents()) {
  for (int a = 0; a < s.num_agents(); ++a) next_downlinks_[a].node = a;
}

idl::FrameRecord FrameEngine::step() {
  begin_frame();
  return finish_frame();
}

void FrameEngine::step(idl::FrameRecord* rec) {
  begin_frame();
  finish_frame(rec);
}

idl::FrameRecord FrameEngine::finish_frame() {
  idl::FrameRecord rec;
  finish_frame(&rec);
  return rec;
}

void FrameEngine::begin_frame() {
  ++frame_;
  for (auto& d : next_downlinks_) d.frame = frame_;
  // The deliveries are cleared after the frame: a host may take their messages meanwhile.
  for (auto& h : hosts_) h->send_taking(frame_, next_downlinks_);
}

void FrameEngine::finish_frame(idl::FrameRecord* out) {
  idl::FrameRecord& rec = *out;
  rec.Clear();
  rec.set_frame(frame_);
  rec.set_lag_s(lag_s_);
  const int n = scenario_.num_agents();
  CollectResult& got = got_;
  got.uplinks.resize(n);
  got.spare.resize(n);
  for (int node = 0; node < n; ++node) {
    auto& u = got.uplinks[node];
    if (!u) continue;
    got.spare[node] = std::move(*u);  // its vectors' memory, for the host to reuse
    u.reset();
  }
  got.late.clear();
  got.invalid = 0;
  got.rejected.clear();
  for (auto& h : hosts_) h->collect(frame_, got);
  for (int node : got.late) rec.add_late(node);
  int invalid = got.invalid;
  auto reject = [&rec](int node, const std::string& reason) {
    auto* r = rec.add_rejected();
    r->set_node(node);
    r->set_reason(reason);
  };
  for (const auto& [node, reason] : got.rejected) reject(node, reason);

  // Uplinks in node order: the run does not depend on the order in which nodes answered.
  for (int node = 0; node < n; ++node) {
    if (down_[node]) continue;
    auto& slot = got.uplinks[node];
    std::shared_ptr<const agent::WireMessage> wire;
    if (slot && slot->transmit && !slot->message.empty())
      wire = agent::make_wire_message(slot->message);
    if (Status st = slot ? validate_uplink(scenario_, node, frame_, *slot, wire.get()) : Status();
        !st) {
      log::warning("frame_engine", "frame %d: dropped uplink of node %d: %s", frame_, node,
                   st.message().c_str());
      ++invalid;
      reject(node, st.message());
      slot.reset();
    }
    if (!slot) {
      rec.add_missing(node);
      ++consecutive_misses_[node];
      const bool give_up = options_.mark_down_on_first_miss ||
                           (options_.realtime_misses_before_down > 0 &&
                            consecutive_misses_[node] >= options_.realtime_misses_before_down);
      if (give_up) {
        down_[node] = true;
        rec.add_went_down(node);
        for (auto& h : hosts_) h->mark_down(node);
        log::warning("frame_engine", "frame %d: node %d marked down (no uplink)", frame_, node);
      }
      continue;
    }
    consecutive_misses_[node] = 0;
    const agent::NodeFrameOutput& u = *slot;
    auto* ur = rec.add_uplinks();
    ur->set_node(node);
    ur->set_status(static_cast<uint32_t>(u.status));
    ur->set_transmit(u.transmit);
    if (u.transmit) ur->set_message(u.message.data(), u.message.size());
    for (int t : u.bundle) ur->add_bundle(t);
    for (int t : u.path) ur->add_path(t);
    ur->set_rejected_messages(u.rejected_messages);
    if (u.transmit) {
      if (tdma_.enqueue_size(frame_, node, u.message.size()) == EnqueueResult::kQueued)
        queued_[node].push_back(std::move(wire));
      else
        rec.set_queue_drops(rec.queue_drops() + 1);
    }
  }
  rec.set_invalid_uplinks(invalid);

  for (auto& d : next_downlinks_) d.deliveries.clear();
  int losses = 0, slots = 0;
  std::vector<int>& granted_to = granted_to_;
  std::vector<int>& delivered_from = delivered_from_;
  granted_to.assign(n, 0);
  delivered_from.assign(n, 0);
  grants_now_.assign(n, 0);
  received_now_.assign(n, 0);
  tdma_.schedule(frame_, &grants_);
  for (const TdmaGrant& g : grants_) {
    slots += g.num_slots;
    ++granted_to[g.sender];
    auto* gr = rec.add_grants();
    gr->set_sender(g.sender);
    gr->set_first_slot(g.first_slot);
    gr->set_num_slots(g.num_slots);
    gr->set_bytes(static_cast<uint32_t>(g.num_bytes));
    gr->set_queue_delay_frames(g.queue_delay_frames);
    const int64_t bits = 8 * static_cast<int64_t>(g.num_bytes);
    const std::shared_ptr<const agent::WireMessage> shared = std::move(queued_[g.sender].front());
    queued_[g.sender].pop_front();
    for (int r = 0; r < n; ++r) {
      if (r == g.sender || down_[r]) continue;
      int& heard = heard_at_[static_cast<size_t>(r) * n + g.sender];
      const bool neighbour = heard > 0 && frame_ - heard <= kNeighbourWindowFrames;
      grants_now_[r] += neighbour;
      if (!link_.delivered(g.sender, r, frame_, g.first_slot, bits)) {
        ++losses;
        continue;
      }
      received_now_[r] += neighbour;
      heard = frame_;
      next_downlinks_[r].deliveries.push_back({g.sender, g.first_slot, shared});
      ++delivered_from[g.sender];
      auto* dr = rec.add_deliveries();
      dr->set_source(g.sender);
      dr->set_receiver(r);
      dr->set_slot(g.first_slot);
    }
  }
  rec.set_link_losses(losses);
  for (int a = 0; a < n; ++a) {
    agent::ChannelFeedback& fb = next_downlinks_[a].feedback;
    fb.queue_length = tdma_.queued(a);
    fb.queue_capacity = scenario_.channel.queue_capacity;
    // Rounded to float as the Downlink carries them: every node kind sees the same values.
    fb.slot_occupancy =
        static_cast<float>(static_cast<double>(slots) / scenario_.channel.slots_per_frame);
    if (granted_to[a] > 0) fb.last_delivered = delivered_from[a] > 0;
    double& grants = neighbour_grants_[a];
    double& received = neighbour_received_[a];
    grants = kReceptionDecay * grants + grants_now_[a];
    received = kReceptionDecay * received + received_now_[a];
    if (grants < 1e-30) grants = received = 0.0;  // no neighbour for ~650 frames: keep the share
    if (grants > 0.0) fb.reception_share = static_cast<float>(std::min(1.0, received / grants));
  }
  rec.set_queued_after(tdma_.total_queued());
}

}  // namespace tacc::channel
