#include "channel_emulator/metrics/episode_metrics.hpp"

namespace tacc::channel {

EpisodeMetrics::EpisodeMetrics(const agent::Scenario& s, int episode_frames)
    : scenario_(s),
      truth_(s.num_agents(), s.num_tasks()),
      tracker_(episode_frames),
      bundles_(s.num_agents()),
      paths_(s.num_agents()),
      down_(s.num_agents(), false) {}

const FrameMetrics& EpisodeMetrics::add(const idl::FrameRecord& f) {
  const int n = num_agents();
  ++frames_;
  bool changed = false;
  for (const auto& u : f.uplinks()) {
    const int node = static_cast<int>(u.node());
    if (node < 0 || node >= n || down_[node]) continue;
    std::vector<int> bundle(u.bundle().begin(), u.bundle().end());
    std::vector<int> path(u.path().begin(), u.path().end());
    if (bundle != bundles_[node] || path != paths_[node]) changed = true;
    bundles_[node] = std::move(bundle);
    paths_[node] = std::move(path);
  }
  for (uint32_t node : f.went_down()) {
    if (node >= static_cast<uint32_t>(n) || down_[node]) continue;
    down_[node] = true;
    bundles_[node].clear();
    paths_[node].clear();
    changed = true;
  }
  if (changed) settled_step_ = static_cast<int>(f.frame());
  last_.truth = truth_.update(bundles_);
  last_.bytes = 0;
  for (const auto& g : f.grants()) last_.bytes += g.bytes();
  last_.changed = changed;
  tracker_.record(static_cast<int>(f.frame()), last_.truth.conflicted_tasks, last_.bytes);
  conflict_ratio_sum_ += last_.truth.conflict_ratio;
  return last_;
}

double EpisodeMetrics::mean_conflict_ratio() const {
  return frames_ > 0 ? conflict_ratio_sum_ / frames_ : 0.0;
}

AllocationQuality EpisodeMetrics::allocation() const {
  std::vector<agent::Bundle> live(num_agents());
  for (int a = 0; a < num_agents(); ++a) {
    live[a].tasks = bundles_[a];
    live[a].path = paths_[a];
  }
  return evaluate_allocation(scenario_, live);
}

}  // namespace tacc::channel
