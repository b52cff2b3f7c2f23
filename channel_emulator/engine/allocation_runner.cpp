#include "channel_emulator/engine/allocation_runner.hpp"

#include <algorithm>

#include "agent/allocation/bid_message.hpp"
#include "agent/allocation/sga.hpp"

namespace tacc::channel {

std::string to_string(AllocationAlgorithm a) {
  switch (a) {
    case AllocationAlgorithm::kSga: return "sga";
    case AllocationAlgorithm::kCbba: return "cbba";
    case AllocationAlgorithm::kAcbba: return "acbba";
  }
  return "?";
}

Result<AllocationAlgorithm> parse_allocation_algorithm(const std::string& text) {
  for (AllocationAlgorithm a :
       {AllocationAlgorithm::kSga, AllocationAlgorithm::kCbba, AllocationAlgorithm::kAcbba})
    if (text == to_string(a)) return a;
  return Error::invalid_argument("must be sga, cbba or acbba, got '" + text + "'");
}

namespace {

bool all_agree(const std::vector<agent::AllocationAgent>& agents) {
  for (size_t a = 1; a < agents.size(); ++a)
    for (size_t t = 0; t < agents[0].beliefs().size(); ++t) {
      const auto& x = agents[0].beliefs()[t];
      const auto& y = agents[a].beliefs()[t];
      if (x.winner != y.winner || x.bid != y.bid) return false;
    }
  return true;
}

}  // namespace

RunResult run_allocation(const agent::Scenario& s, Medium& medium, const RunOptions& o) {
  RunResult r;
  r.episode_steps = o.max_steps > 0 ? o.max_steps : s.episode_frames;
  if (o.algorithm == AllocationAlgorithm::kSga) {
    r.bundles = agent::sequential_greedy(s);
    r.quality = evaluate_allocation(s, r.bundles);
    r.converged = r.quality.conflicted_tasks == 0;
    return r;
  }

  agent::AllocationOptions ao;
  ao.protocol =
      o.algorithm == AllocationAlgorithm::kCbba ? agent::Protocol::kCbba : agent::Protocol::kAcbba;
  ao.acbba_rules = o.acbba_rules;
  ao.refresh_period_steps = o.acbba_refresh_period_steps;
  std::vector<agent::AllocationAgent> agents;
  agents.reserve(s.num_agents());
  for (int a = 0; a < s.num_agents(); ++a) agents.emplace_back(s, a, ao);
  const agent::DecodeLimits limits{s.num_agents(), s.num_tasks()};

  ConvergenceTracker tracker(r.episode_steps);
  std::vector<uint64_t> revision(agents.size(), 0);
  std::vector<agent::Bundle> bundles(agents.size());
  int quiet_steps = 0;
  for (int step = 1; step <= r.episode_steps; ++step) {
    StepRecord rec;
    rec.step = step;
    for (Delivery& d : medium.deliver(step)) {
      ++rec.deliveries;
      auto msg = agent::decode(d.bytes, limits);
      if (!msg) {
        ++r.rejected_messages;
        continue;
      }
      if (!agents[d.receiver].receive(*msg, step)) ++r.rejected_messages;
    }
    bool changed = false;
    for (auto& ag : agents) ag.compute(step);
    for (size_t a = 0; a < agents.size(); ++a) {
      if (agents[a].revision() != revision[a]) changed = true;
      revision[a] = agents[a].revision();
      bundles[a] = agents[a].bundle();
    }
    if (changed) r.settled_step = step;
    bool pending = false;
    for (auto& ag : agents) {
      auto msg = ag.outgoing(step);
      if (!msg) continue;
      pending = true;
      const auto bytes = agent::encode(*msg);
      rec.bytes += static_cast<int64_t>(bytes.size());
      rec.slots +=
          static_cast<int>((8 * bytes.size() + s.channel.mtu_bits - 1) / s.channel.mtu_bits);
      ++rec.messages;
      medium.send(step, ag.id(), bytes);
    }
    rec.conflicted_tasks = count_conflicted_tasks(s.num_tasks(), bundles);
    tracker.record(step, rec.conflicted_tasks, rec.bytes);
    r.messages_sent += rec.messages;
    r.deliveries += rec.deliveries;
    r.peak_slots_per_step = std::max(r.peak_slots_per_step, rec.slots);
    r.steps.push_back(rec);

    quiet_steps = changed ? 0 : quiet_steps + 1;
    if (o.stop_when_settled && quiet_steps > medium.max_delay_steps()) {
      const bool acbba_done = o.algorithm == AllocationAlgorithm::kAcbba &&
                              o.acbba_refresh_period_steps == 0 && !pending && medium.idle();
      const bool cbba_done = o.algorithm == AllocationAlgorithm::kCbba && all_agree(agents);
      if (acbba_done || cbba_done) break;
    }
  }
  r.bundles = bundles;
  r.quality = evaluate_allocation(s, r.bundles);
  r.steps_run = tracker.steps();
  // Stopped early: every skipped step would repeat the last (ACBBA silent, CBBA resending the
  // same full state), and eq. 20 is over the whole episode.
  if (r.steps_run < r.episode_steps && !r.steps.empty())
    tracker.repeat_last_step(r.episode_steps, r.steps.back().bytes);
  r.converged = tracker.converged();
  r.censored = tracker.censored();
  r.convergence_step = tracker.convergence_step();
  r.total_bytes = tracker.total_bytes();
  r.overhead_bytes_per_step = tracker.overhead_bytes_per_step();
  r.max_conflicted_tasks = tracker.max_conflicted();
  return r;
}

}  // namespace tacc::channel
