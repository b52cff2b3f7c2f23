// Checkpoint selection (tacc_trainer --select-every K): every K iterations the policy is run
// greedily on the selection seeds (neither training nor evaluation seeds) and DIR/best_policy.pb
// keeps the best so far among the candidates that qualify; DIR/selection.csv lists every
// candidate. The final iterate is not always the best. The selection's best so far is kept in
// the checkpoint, so that a resumed run goes on choosing among the same candidates.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "agent/common/status.hpp"
#include "agent/gate/gate_policy.hpp"
#include "idl/policy.pb.h"
#include "trainer/env/episode_scenarios.hpp"
#include "trainer/env/inprocess.hpp"

namespace tacc::trainer {

// A candidate's score on the selection seeds (means over the episodes).
struct SelectionScore {
  double episode_reward = 0.0;     // mean episode reward (EpisodeOutcome::mean_reward)
  double convergence_frame = 0.0;  // mean t*
  double kb_per_decision = 0.0;    // bytes per gate decision / 1000, over all the episodes
  double converged_share = 0.0;  // share of the episodes that converged (conflict-free at the end)
  double transmit_share = 0.0;   // share of the gate decisions that transmitted
};

SelectionScore score_episodes(const std::vector<EpisodeOutcome>& episodes);

// Whether a candidate may be kept at all: it converges on every selection seed. A policy that
// never transmits where messages are needed leaves conflicts, so it does not qualify either.
bool qualifies(const SelectionScore& score);

// The rule, among the candidates that qualify (the others are never kept): one within the cost
// limit (feasible) beats one over it; among the feasible the highest episode reward wins, among
// the infeasible the cheapest. Ties keep the earlier one.
class BestCandidate {
 public:
  explicit BestCandidate(double cost_limit_kb) : cost_limit_kb_(cost_limit_kb) {}
  // Whether `score` is within the cost limit.
  bool feasible(const SelectionScore& score) const;
  // Whether `score` qualifies and beats the best so far (the first qualifying candidate always
  // does); if so it becomes the best.
  bool offer(const SelectionScore& score);
  // Puts back a best kept in a checkpoint (feasible as recorded).
  void restore(const SelectionScore& best, bool feasible);
  bool has_best() const { return have_best_; }
  bool best_feasible() const { return best_feasible_; }

 private:
  double cost_limit_kb_;
  bool have_best_ = false, best_feasible_ = false;
  double best_reward_ = 0.0, best_cost_kb_ = 0.0;
};

struct SelectionOptions {
  uint64_t first_seed = 900001;  // the selection seeds, both included
  uint64_t last_seed = 900010;
  int threads = 2;
  RewardKind reward = RewardKind::kConflicts;
  double cost_limit_kb = 0.0;  // c_sup
};

// The selection rounds of one run, writing into `dir`. Not thread-safe.
class CheckpointSelection {
 public:
  // A fresh selection starts DIR/selection.csv afresh (header line). A resumed one (`resumed`:
  // the checkpoint's state) appends to it (the run has cut it back to the checkpoint) and puts
  // the checkpoint's best back into best_policy.pb (or removes a best_policy.pb from after the
  // checkpoint, when none qualified by then). Errors are reported by status(). With a family
  // (`scenarios`), selection seed s runs the family's draw for s: held-out scenarios, since the
  // selection seeds are never training seeds.
  CheckpointSelection(const std::filesystem::path& dir, const idl::Scenario& scenario,
                      const SelectionOptions& options,
                      const idl::SelectionState* resumed = nullptr);
  CheckpointSelection(const std::filesystem::path& dir, EpisodeScenarios scenarios,
                      const SelectionOptions& options,
                      const idl::SelectionState* resumed = nullptr);
  Status status() const { return status_; }

  // Scores `policy` (greedy, on the selection seeds, in this process), appends its row to
  // selection.csv and, if it qualifies and is the best so far, saves it as best_policy.pb with
  // `iteration` as its version. Errors: I/O (best_policy.pb).
  Status consider(const agent::GatePolicy& policy, int iteration, const std::string& trained_by);

  // The best so far, with its policy, for the checkpoint.
  const idl::SelectionState& state() const { return state_; }

 private:
  std::filesystem::path dir_;
  EpisodeScenarios scenarios_;
  SelectionOptions o_;
  BestCandidate best_;
  idl::SelectionState state_;
  std::ofstream csv_;
  Status status_;
};

// The header of selection.csv (with its newline).
extern const char* const kSelectionCsvHeader;

}  // namespace tacc::trainer
