#include "trainer/training/selection.hpp"

namespace tacc::trainer {

SelectionScore score_episodes(const std::vector<EpisodeOutcome>& episodes) {
  const int n = static_cast<int>(episodes.size());
  SelectionScore s;
  double cost = 0, decided = 0;
  for (const auto& e : episodes) {
    s.episode_reward += e.mean_reward / n;
    s.convergence_frame += static_cast<double>(e.convergence_frame) / n;
    for (const auto& d : e.decisions) cost += d.cost, ++decided;
  }
  s.kb_per_decision = decided ? cost / decided / 1000.0 : 0.0;
  return s;
}

bool BestCandidate::feasible(const SelectionScore& s) const {
  return s.kb_per_decision <= cost_limit_kb_;
}

bool BestCandidate::offer(const SelectionScore& s) {
  const bool ok = feasible(s);
  const bool better = !have_best_ || (ok && !best_feasible_) ||
                      (ok == best_feasible_ &&
                       (ok ? s.episode_reward > best_reward_ : s.kb_per_decision < best_cost_kb_));
  if (better) {
    have_best_ = true;
    best_feasible_ = ok;
    best_reward_ = s.episode_reward;
    best_cost_kb_ = s.kb_per_decision;
  }
  return better;
}

CheckpointSelection::CheckpointSelection(const std::filesystem::path& dir,
                                         const idl::Scenario& scenario,
                                         const SelectionOptions& options)
    : dir_(dir),
      scenario_(scenario),
      o_(options),
      best_(options.cost_limit_kb),
      csv_(dir / "selection.csv", std::ios::trunc) {
  csv_ << "iteration,episode_reward,convergence_frame,bytes_per_decision,within_limit,best\n";
}

Status CheckpointSelection::consider(const agent::GatePolicy& policy, int iteration,
                                     const std::string& trained_by) {
  const int n = static_cast<int>(o_.last_seed - o_.first_seed + 1);
  std::vector<EpisodeOutcome> episodes(n);
  parallel_for(n, o_.threads, [&](int e) {
    episodes[e] = run_episode(scenario_, o_.first_seed + e, policy, true, e, o_.reward);
  });
  const SelectionScore score = score_episodes(episodes);
  const bool feasible = best_.feasible(score);
  const bool better = best_.offer(score);
  if (better)
    if (auto st = policy.save((dir_ / "best_policy.pb").string(), iteration, trained_by); !st)
      return st;
  csv_ << iteration << "," << score.episode_reward << "," << score.convergence_frame << ","
       << 1000 * score.kb_per_decision << "," << (feasible ? 1 : 0) << "," << (better ? 1 : 0)
       << "\n";
  csv_.flush();
  return {};
}

}  // namespace tacc::trainer
