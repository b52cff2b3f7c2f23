// Checkpoint selection (tacc_trainer --select-every K): every K iterations the policy is run
// greedily on the selection seeds (neither training nor evaluation seeds) and DIR/best_policy.pb
// keeps the best so far; DIR/selection.csv lists every candidate. The final iterate is not always
// the best. The selection restarts with the run (it is not kept in checkpoints).
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "agent/common/status.hpp"
#include "agent/gate/gate_policy.hpp"
#include "trainer/env/inprocess.hpp"

namespace tacc::trainer {

// A candidate's score on the selection seeds (means over the episodes).
struct SelectionScore {
  double episode_reward = 0.0;     // mean episode reward (EpisodeOutcome::mean_reward)
  double convergence_frame = 0.0;  // mean t*
  double kb_per_decision = 0.0;    // bytes per gate decision / 1000, over all the episodes
};

SelectionScore score_episodes(const std::vector<EpisodeOutcome>& episodes);

// The rule: a candidate within the cost limit (feasible) beats one over it; among the feasible the
// highest episode reward wins, among the infeasible the cheapest. Ties keep the earlier one.
class BestCandidate {
 public:
  explicit BestCandidate(double cost_limit_kb) : cost_limit_kb_(cost_limit_kb) {}
  // Whether `score` is within the cost limit.
  bool feasible(const SelectionScore& score) const;
  // Whether `score` beats the best so far (the first candidate always does); if so it becomes
  // the best.
  bool offer(const SelectionScore& score);

 private:
  double cost_limit_kb_;
  bool have_best_ = false, best_feasible_ = false;
  double best_reward_ = 0.0, best_cost_kb_ = 0.0;
};

struct SelectionOptions {
  uint64_t first_seed = 900001;  // the selection seeds, both included
  uint64_t last_seed = 900010;
  int threads = 2;
  RewardKind reward = RewardKind::kEq3;
  double cost_limit_kb = 0.0;  // c_sup
};

// The selection rounds of one run, writing into `dir`. Not thread-safe.
class CheckpointSelection {
 public:
  // Starts DIR/selection.csv afresh (header line). `scenario` must outlive this object.
  CheckpointSelection(const std::filesystem::path& dir, const idl::Scenario& scenario,
                      const SelectionOptions& options);
  // Scores `policy` (greedy, on the selection seeds, in this process), appends its row to
  // selection.csv and, if it is the best so far, saves it as best_policy.pb with `iteration` as
  // its version. Errors: I/O (best_policy.pb).
  Status consider(const agent::GatePolicy& policy, int iteration, const std::string& trained_by);

 private:
  std::filesystem::path dir_;
  const idl::Scenario& scenario_;
  SelectionOptions o_;
  BestCandidate best_;
  std::ofstream csv_;
};

}  // namespace tacc::trainer
