#include "channel_emulator/metrics/ground_truth.hpp"

#include <algorithm>

namespace tacc::channel {

GroundTruth::GroundTruth(int num_agents, int num_tasks)
    : n_(num_agents), m_(num_tasks), holders_(num_tasks, 0) {}

FrameTruth GroundTruth::update(const std::vector<std::vector<int>>& bundles) {
  std::fill(holders_.begin(), holders_.end(), 0);
  for (const auto& b : bundles)
    for (int t : b)
      if (t >= 0 && t < m_) ++holders_[t];
  FrameTruth f;
  double pairs = 0.0;  // sum over ordered pairs (j, k), j != k, of |p_j cap p_k|
  for (int h : holders_) {
    if (h > 1) ++f.conflicted_tasks;
    pairs += static_cast<double>(h) * (h - 1);
  }
  f.conflict_ratio = m_ > 0 ? static_cast<double>(f.conflicted_tasks) / m_ : 0.0;
  f.summed_conflicts = n_ > 0 ? pairs / n_ : 0.0;
  f.reward = previous_ - f.summed_conflicts;
  previous_ = f.summed_conflicts;
  return f;
}

}  // namespace tacc::channel
