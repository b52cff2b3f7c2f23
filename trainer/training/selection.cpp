#include "trainer/training/selection.hpp"

#include <system_error>

namespace tacc::trainer {

const char* const kSelectionCsvHeader =
    "iteration,episode_reward,convergence_frame,bytes_per_decision,within_limit,best,"
    "converged_share,transmit_share,qualifies\n";

SelectionScore score_episodes(const std::vector<EpisodeOutcome>& episodes) {
  const int n = static_cast<int>(episodes.size());
  SelectionScore s;
  double cost = 0, decided = 0, sent = 0;
  for (const auto& e : episodes) {
    s.episode_reward += e.mean_reward / n;
    s.convergence_frame += static_cast<double>(e.convergence_frame) / n;
    s.converged_share += e.converged ? 1.0 / n : 0.0;
    for (const auto& d : e.decisions) cost += d.cost, sent += d.action, ++decided;
  }
  s.kb_per_decision = decided ? cost / decided / 1000.0 : 0.0;
  s.transmit_share = decided ? sent / decided : 0.0;
  return s;
}

// Every episode converged (a share summed from n terms of 1/n may fall a rounding short of 1).
bool qualifies(const SelectionScore& s) { return s.converged_share > 1.0 - 1e-9; }

bool BestCandidate::feasible(const SelectionScore& s) const {
  return s.kb_per_decision <= cost_limit_kb_;
}

bool BestCandidate::offer(const SelectionScore& s) {
  if (!qualifies(s)) return false;
  const bool ok = feasible(s);
  const bool better = !have_best_ || (ok && !best_feasible_) ||
                      (ok == best_feasible_ &&
                       (ok ? s.episode_reward > best_reward_ : s.kb_per_decision < best_cost_kb_));
  if (better) restore(s, ok);
  return better;
}

void BestCandidate::restore(const SelectionScore& s, bool feasible) {
  have_best_ = true;
  best_feasible_ = feasible;
  best_reward_ = s.episode_reward;
  best_cost_kb_ = s.kb_per_decision;
}

CheckpointSelection::CheckpointSelection(const std::filesystem::path& dir,
                                         const idl::Scenario& scenario,
                                         const SelectionOptions& options,
                                         const idl::SelectionState* resumed)
    : CheckpointSelection(dir, EpisodeScenarios::fixed(scenario), options, resumed) {}

CheckpointSelection::CheckpointSelection(const std::filesystem::path& dir,
                                         EpisodeScenarios scenarios,
                                         const SelectionOptions& options,
                                         const idl::SelectionState* resumed)
    : dir_(dir),
      scenarios_(std::move(scenarios)),
      o_(options),
      best_(options.cost_limit_kb),
      csv_(dir / "selection.csv", resumed ? std::ios::app : std::ios::trunc) {
  if (!resumed) {
    csv_ << kSelectionCsvHeader;
  } else {
    state_ = *resumed;
    const auto best = dir_ / "best_policy.pb";
    if (state_.has_best()) {
      SelectionScore s;
      s.episode_reward = state_.best_reward();
      s.kb_per_decision = state_.best_cost_kb();
      best_.restore(s, state_.best_feasible());
      auto policy = agent::GatePolicy::from_proto(state_.best_policy());
      if (!policy)
        status_ = policy.error();
      else
        status_ = policy->save(best.string(), state_.best_policy().version(),
                               state_.best_policy().trained_by());
    } else {
      std::error_code ec;
      std::filesystem::remove(best, ec);
    }
  }
  if (status_ && !csv_)
    status_ = Error::io_error((dir / "selection.csv").string() + ": cannot write");
}

Status CheckpointSelection::consider(const agent::GatePolicy& policy, int iteration,
                                     const std::string& trained_by) {
  const int n = static_cast<int>(o_.last_seed - o_.first_seed + 1);
  std::vector<EpisodeOutcome> episodes(n);
  parallel_for(n, o_.threads, [&](int e) {
    const uint64_t seed = o_.first_seed + e;
    episodes[e] = run_episode(scenarios_.at(seed), seed, policy, true, e, o_.reward);
  });
  const SelectionScore score = score_episodes(episodes);
  const bool feasible = best_.feasible(score);
  const bool better = best_.offer(score);
  if (better) {
    if (auto st = policy.save((dir_ / "best_policy.pb").string(), iteration, trained_by); !st)
      return st;
    state_.set_has_best(true);
    state_.set_best_iteration(static_cast<uint32_t>(iteration));
    state_.set_best_feasible(feasible);
    state_.set_best_reward(score.episode_reward);
    state_.set_best_cost_kb(score.kb_per_decision);
    state_.set_best_convergence_frame(score.convergence_frame);
    state_.set_best_transmit_share(score.transmit_share);
    *state_.mutable_best_policy() = policy.to_proto(iteration, trained_by);
  }
  csv_ << iteration << "," << score.episode_reward << "," << score.convergence_frame << ","
       << 1000 * score.kb_per_decision << "," << (feasible ? 1 : 0) << "," << (better ? 1 : 0)
       << "," << score.converged_share << "," << score.transmit_share << ","
       << (qualifies(score) ? 1 : 0) << "\n";
  csv_.flush();
  return {};
}

}  // namespace tacc::trainer
