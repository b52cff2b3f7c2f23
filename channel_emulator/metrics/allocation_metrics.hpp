// The paper's metrics over the environment's ground truth (every agent's bundle and path).
//   eq. 1  global reward J: sum over agents of S_j(p_j) (eq. 22); a task claimed by several
//          agents is credited once, to the claimant that scores it highest
//   eq. 19 conflict ratio: |{k : more than one agent holds k}| / m
//   eq. 20 overhead: B_overhead = (1 / t_max) sum_{t=1..t_max} B_t, B_t the bytes all agents
//          send in step t and t_max the episode's steps: overhead_bytes_per_step() below, the
//          one definition the emulator (per TDMA frame), the trainer's cost, tacc_eval and
//          tacc_allocate all use. A run stopped before its episode ends, once nothing can change
//          (tacc_allocate's early stop), records the steps it skipped as what they would have
//          been (ConvergenceTracker::repeat_last_step), so stopping early never changes it
//   eq. 21 convergence step t*: the first step t such that the allocation is conflict-free after
//          t and after every later step of the run; if the last step still has a conflict, t* is
//          censored at the episode length (converged = false)
#pragma once

#include <cstdint>
#include <vector>

#include "agent/allocation/bundle.hpp"
#include "agent/scenario/scenario.hpp"

namespace tacc::channel {

struct AllocationQuality {
  int conflicted_tasks = 0;
  double conflict_ratio = 0.0;
  double total_reward = 0.0;
  int unassigned_tasks = 0;
  int late_tasks = 0;
};

// eq. 20 for `total_bytes` sent over an episode of `t_max` steps; 0 for t_max <= 0. B/step.
double overhead_bytes_per_step(int64_t total_bytes, int t_max);

// `bundles[a]` is agent a's bundle and path.
int count_conflicted_tasks(int num_tasks, const std::vector<agent::Bundle>& bundles);
AllocationQuality evaluate_allocation(const agent::Scenario& scenario,
                                      const std::vector<agent::Bundle>& bundles);

// Tracks eq. 20 and 21 step by step.
class ConvergenceTracker {
 public:
  explicit ConvergenceTracker(int episode_steps) : episode_steps_(episode_steps) {}
  // Report the state after step `step` (1-based, increasing).
  void record(int step, int conflicted_tasks, int64_t bytes);
  // Records steps() + 1 .. `through_step` as exact repeats of the last one recorded (its
  // conflicts and `bytes` each): for a run stopped early because every later step would be
  // identical (tacc_allocate: ACBBA silent, CBBA resending the same full state).
  void repeat_last_step(int through_step, int64_t bytes);
  int convergence_step() const;  // t*
  bool converged() const { return last_step_ == 0 || last_conflicted_ == 0; }
  bool censored() const { return !converged(); }
  int max_conflicted() const { return max_conflicted_; }
  int64_t total_bytes() const { return total_bytes_; }
  // The bytes of the steps before t* (1 to t* - 1: up to the last step with a conflict; every
  // step while censored) and from t* on. They add up to total_bytes().
  int64_t bytes_before_convergence() const { return bytes_through_last_conflict_; }
  int64_t bytes_after_convergence() const { return total_bytes_ - bytes_through_last_conflict_; }
  int steps() const { return last_step_; }
  // eq. 20 over the steps recorded (an episode's t_max once it is complete).
  double overhead_bytes_per_step() const;

 private:
  int episode_steps_;
  int last_step_ = 0;
  int last_conflicted_ = 0;
  int last_conflict_step_ = 0;  // last step after which there was a conflict
  int max_conflicted_ = 0;
  int64_t total_bytes_ = 0;
  int64_t bytes_through_last_conflict_ = 0;  // total_bytes_ after last_conflict_step_
};

}  // namespace tacc::channel
