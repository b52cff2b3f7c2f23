#include "channel_emulator/metrics/allocation_metrics.hpp"

#include <algorithm>

#include "agent/allocation/scoring.hpp"

namespace tacc::channel {

double overhead_bytes_per_step(int64_t total_bytes, int t_max) {
  return t_max > 0 ? static_cast<double>(total_bytes) / t_max : 0.0;
}

int count_conflicted_tasks(int num_tasks, const std::vector<agent::Bundle>& bundles) {
  std::vector<int> holders(num_tasks, 0);
  for (const auto& b : bundles)
    for (int t : b.tasks) ++holders[t];
  return static_cast<int>(
      std::count_if(holders.begin(), holders.end(), [](int h) { return h > 1; }));
}

AllocationQuality evaluate_allocation(const agent::Scenario& s,
                                      const std::vector<agent::Bundle>& bundles) {
  const int m = s.num_tasks();
  AllocationQuality q;
  std::vector<int> holders(m, 0);
  std::vector<double> best(m, 0.0);
  std::vector<bool> on_time(m, false);
  for (size_t a = 0; a < bundles.size(); ++a) {
    const agent::Scorer scorer(s, static_cast<int>(a));
    const auto& path = bundles[a].path;
    for (size_t i = 0; i < path.size(); ++i) {
      const int t = path[i];
      ++holders[t];
      const double arrival = scorer.arrival_time_s(path, static_cast<int>(i));
      const bool late = s.tasks[t].deadline_s && arrival > *s.tasks[t].deadline_s;
      // The task's own contribution: the score of the path prefix ending at it, minus before.
      const double contribution = scorer.path_score(std::span<const int>(path.data(), i + 1)) -
                                  scorer.path_score(std::span<const int>(path.data(), i));
      best[t] = std::max(best[t], contribution);
      if (!late) on_time[t] = true;
    }
  }
  for (int t = 0; t < m; ++t) {
    if (holders[t] > 1) ++q.conflicted_tasks;
    if (holders[t] == 0) ++q.unassigned_tasks;
    if (holders[t] > 0 && !on_time[t]) ++q.late_tasks;
    q.total_reward += best[t];
  }
  q.conflict_ratio = m > 0 ? static_cast<double>(q.conflicted_tasks) / m : 0.0;
  return q;
}

void ConvergenceTracker::record(int step, int conflicted_tasks, int64_t bytes) {
  last_step_ = step;
  last_conflicted_ = conflicted_tasks;
  max_conflicted_ = std::max(max_conflicted_, conflicted_tasks);
  total_bytes_ += bytes;
  if (conflicted_tasks > 0) {
    last_conflict_step_ = step;
    bytes_through_last_conflict_ = total_bytes_;
  }
}

int ConvergenceTracker::convergence_step() const {
  if (censored()) return episode_steps_;
  return last_conflict_step_ + 1 > last_step_ ? last_step_ : last_conflict_step_ + 1;
}

void ConvergenceTracker::repeat_last_step(int through_step, int64_t bytes) {
  for (int step = last_step_ + 1; step <= through_step; ++step)
    record(step, last_conflicted_, bytes);
}

double ConvergenceTracker::overhead_bytes_per_step() const {
  return channel::overhead_bytes_per_step(total_bytes_, last_step_);
}

}  // namespace tacc::channel
