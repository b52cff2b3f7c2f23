#include "channel_emulator/metrics/run_accumulator.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>

#include "agent/allocation/scoring.hpp"
#include "agent/node/agent_node.hpp"
#include "channel_emulator/metrics/run_verdict.hpp"

namespace tacc::channel {

RunAccumulator::RunAccumulator(const agent::Scenario& s, const idl::RecordHeader& header)
    : scenario_(s),
      header_(header),
      metrics_(s, static_cast<int>(header.frames())),
      down_at_(s.num_agents(), 0),
      rounds_(s.num_agents(), 0),
      transmissions_(s.num_agents(), 0),
      last_bundle_(s.num_agents()),
      never_connected_(s.num_agents(), false),
      rejected_(s.num_agents(), 0),
      down_reason_(s.num_agents()),
      non_finite_(s.num_agents(), false) {
  for (uint32_t node : header.never_connected())
    if (node < static_cast<uint32_t>(s.num_agents())) never_connected_[node] = true;
}

std::string RunAccumulator::algorithm_of_gate(const std::string& gate) {
  if (gate.empty() || gate == "always") return "acbba";
  if (gate.rfind("policy:", 0) == 0) return "tacc";
  // Always-transmit ACBBA: the value summaries have given it since before the gate was spelled
  // `acbba` on the command line (agent/gate/gate_flags.hpp); scripts read it.
  if (gate == "acbba") return "acbba+full";
  return "acbba+" + gate;
}

std::string RunAccumulator::csv_header() {
  return "frame,conflicted_tasks,conflict_ratio,reward,bytes,senders,slots_used,queued,deliveries,"
         "link_losses,queue_drops,invalid_uplinks,missing_uplinks,busy_nodes,live_nodes\n";
}

std::string RunAccumulator::add(const idl::FrameRecord& f) {
  const int n = scenario_.num_agents();
  ++frames_;
  int busy = 0;
  for (const auto& u : f.uplinks()) {
    const int node = static_cast<int>(u.node());
    if (node < 0 || node >= n || metrics_.down(node)) continue;
    last_bundle_[node].assign(u.bundle().begin(), u.bundle().end());
    if (u.status() == static_cast<uint32_t>(agent::NodeStatus::kDecided)) ++rounds_[node];
    if (u.status() == static_cast<uint32_t>(agent::NodeStatus::kBusy)) ++busy;
    channel_.set_rejected_by_nodes(channel_.rejected_by_nodes() + u.rejected_messages());
  }
  // A refused uplink that left its node without one for this frame explains the miss.
  std::vector<std::string>& refused = refused_;  // kept for its memory; empty but in such frames
  if (f.rejected_size() > 0 || !refused.empty()) refused.assign(f.rejected_size() > 0 ? n : 0, {});
  auto refused_of = [&refused](uint32_t node) -> const std::string& {
    static const std::string kNone;
    return node < refused.size() ? refused[node] : kNone;
  };
  for (const auto& r : f.rejected()) {
    if (r.node() >= static_cast<uint32_t>(n)) continue;
    ++rejected_[r.node()];
    refused[r.node()] = r.reason();
  }
  for (uint32_t node : f.missing())
    if (node < static_cast<uint32_t>(n) && !refused_of(node).empty() &&
        is_non_finite_bid(refused_of(node)))
      non_finite_[node] = true;
  for (uint32_t node : f.went_down())
    if (node < static_cast<uint32_t>(n) && !metrics_.down(static_cast<int>(node))) {
      down_at_[node] = static_cast<int>(f.frame());
      down_reason_[node] = never_connected_[node]   ? "never connected"
                           : !refused_of(node).empty() ? "uplinks refused: " + refused_of(node)
                                                    : "no uplink";
    }
  const FrameMetrics& m = metrics_.add(f);
  const FrameTruth& t = m.truth;
  const int64_t bytes = m.bytes;
  int senders = 0, slots = 0;
  std::vector<char>& sent = sent_;  // kept for its memory
  sent.assign(n, 0);
  for (const auto& g : f.grants()) {
    slots += static_cast<int>(g.num_slots());
    queue_delay_sum_ += g.queue_delay_frames();
    if (g.sender() < static_cast<uint32_t>(n) && !sent[g.sender()]) {
      sent[g.sender()] = 1;
      ++senders;
      ++transmissions_[g.sender()];
    }
  }
  channel_.set_slots_used(channel_.slots_used() + slots);
  peak_slots_ = std::max(peak_slots_, slots);
  int offered = 0;
  for (const auto& u : f.uplinks()) offered += u.transmit() ? 1 : 0;
  channel_.set_messages_offered(channel_.messages_offered() + offered);
  channel_.set_messages_granted(channel_.messages_granted() + f.grants_size());
  channel_.set_queue_drops(channel_.queue_drops() + f.queue_drops());
  channel_.set_queued_at_end(f.queued_after());
  channel_.set_deliveries(channel_.deliveries() + f.deliveries_size());
  channel_.set_link_losses(channel_.link_losses() + f.link_losses());
  channel_.set_invalid_uplinks(channel_.invalid_uplinks() + f.invalid_uplinks());
  channel_.set_missing_uplinks(channel_.missing_uplinks() + f.missing_size());
  channel_.set_late_uplinks(channel_.late_uplinks() + f.late_size());
  channel_.set_expected_uplinks(channel_.expected_uplinks() + f.uplinks_size() + f.missing_size());
  channel_.set_rejected_uplinks(channel_.rejected_uplinks() + f.rejected_size());
  max_lag_s_ = std::max(max_lag_s_, f.lag_s());
  final_lag_s_ = f.lag_s();
  int live = 0;
  for (int a = 0; a < n; ++a) live += metrics_.down(a) ? 0 : 1;
  // The row as printf's "%u,%d,%.6f,%.6f,%lld,%d,%d,%u,%d,%u,%u,%u,%d,%d,%d\n" writes it
  // (std::to_chars: the same digits, without the format parsing).
  // Sized for the longest row: 13 integers of at most 20 characters and two doubles in fixed
  // notation of at most 317 (sign, 309 digits, point, 6 decimals), each with its separator, so
  // no to_chars below can run out of room (a huge finite reward is printed in full, as printf).
  constexpr size_t kLongestRow = 13 * (20 + 1) + 2 * (317 + 1) + 1;
  char row[kLongestRow + 16];
  char* p = row;
  char* const end = row + sizeof row - 2;  // room for the last separator and the newline
  auto put = [&](auto v, bool comma) {
    p = std::to_chars(p, end, v).ptr;
    if (comma) *p++ = ',';
  };
  auto put_fixed6 = [&](double v) {
    p = std::to_chars(p, end, v, std::chars_format::fixed, 6).ptr;
    *p++ = ',';
  };
  put(f.frame(), true);
  put(t.conflicted_tasks, true);
  put_fixed6(t.conflict_ratio);
  put_fixed6(t.reward);
  put(static_cast<long long>(bytes), true);
  put(senders, true);
  put(slots, true);
  put(f.queued_after(), true);
  put(f.deliveries_size(), true);
  put(f.link_losses(), true);
  put(f.queue_drops(), true);
  put(f.invalid_uplinks(), true);
  put(f.missing_size(), true);
  put(busy, true);
  put(live, false);
  *p++ = '\n';
  return std::string(row, p);
}

idl::RunSummary RunAccumulator::summary() const {
  idl::RunSummary s;
  s.set_algorithm(algorithm_of_gate(header_.provenance().gate()));
  s.set_medium("tdma");
  s.set_scenario(scenario_.name);
  s.set_seed(header_.seed());
  s.set_clock(header_.clock());
  const ConvergenceTracker& tracker = metrics_.convergence();
  s.set_converged(tracker.converged());
  s.set_censored(tracker.censored());
  s.set_convergence_step(tracker.convergence_step());
  s.set_settled_step(metrics_.settled_step());
  s.set_steps_run(frames_);
  s.set_episode_steps(static_cast<int>(header_.frames()));

  const AllocationQuality q = metrics_.allocation();
  auto* m = s.mutable_metrics();
  m->set_conflict_ratio(q.conflict_ratio);
  m->set_total_reward(q.total_reward);
  m->set_overhead_bytes_per_step(tracker.overhead_bytes_per_step());
  m->set_unassigned_tasks(q.unassigned_tasks);
  m->set_late_tasks(q.late_tasks);
  m->set_total_bytes(tracker.total_bytes());
  m->set_messages_sent(static_cast<int32_t>(channel_.messages_granted()));
  m->set_deliveries(static_cast<int32_t>(channel_.deliveries()));
  m->set_rejected_messages(static_cast<int32_t>(channel_.rejected_by_nodes()));
  m->set_max_conflicted_tasks(tracker.max_conflicted());
  m->set_peak_slots_per_step(peak_slots_);
  m->set_slots_per_frame(scenario_.channel.slots_per_frame);

  *s.mutable_channel() = channel_;
  const double offered_slots = static_cast<double>(frames_) * scenario_.channel.slots_per_frame;
  s.mutable_channel()->set_mean_slot_occupancy(
      offered_slots > 0 ? channel_.slots_used() / offered_slots : 0.0);
  s.mutable_channel()->set_mean_queue_delay_frames(channel_.messages_granted() > 0
                                                       ? static_cast<double>(queue_delay_sum_) /
                                                             channel_.messages_granted()
                                                       : 0.0);

  for (int a = 0; a < scenario_.num_agents(); ++a) {
    const agent::Scorer scorer(scenario_, a);
    const std::vector<int>& path = metrics_.path(a);
    if (!metrics_.down(a)) {
      auto* as = s.add_assignments();
      as->set_agent(a);
      for (size_t i = 0; i < path.size(); ++i) {
        as->add_path(path[i]);
        as->add_arrival_s(scorer.arrival_time_s(path, static_cast<int>(i)));
      }
      as->set_score(scorer.path_score(path));
    } else {
      s.add_lost_nodes(a);
    }
    auto* ns = s.add_nodes();
    ns->set_node(a);
    ns->set_kind(a < header_.nodes_size() ? header_.nodes(a).kind() : "");
    ns->set_status(metrics_.down(a) ? "down" : "ok");
    ns->set_down_at_frame(down_at_[a]);
    ns->set_rounds(rounds_[a]);
    ns->set_transmissions(transmissions_[a]);
    for (int t : last_bundle_[a]) ns->add_last_bundle(t);
    ns->set_connected(!never_connected_[a]);
    ns->set_down_reason(metrics_.down(a) ? down_reason_[a] : "");
    ns->set_rejected_uplinks(rejected_[a]);
    if (never_connected_[a]) s.add_never_connected(a);
  }
  s.mutable_realtime()->set_max_lag_s(max_lag_s_);
  s.mutable_realtime()->set_final_lag_s(final_lag_s_);
  s.mutable_realtime()->set_max_lag_bound_s(header_.verdict_bounds().max_lag_s());
  s.set_interrupted(frames_ < static_cast<int>(header_.frames()));
  *s.mutable_verdict_bounds() = header_.verdict_bounds();
  *s.mutable_provenance() = header_.provenance();
  RunFacts facts;
  for (int a = 0; a < scenario_.num_agents(); ++a)
    if (non_finite_[a]) facts.non_finite_bids.push_back(a);
  judge_run(facts, &s);
  return s;
}

}  // namespace tacc::channel
