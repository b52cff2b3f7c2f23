// Search-and-rescue scoring (paper eq. 22-24) and best-position insertion.
//
// How we read the paper. For agent j and task k:
//   d_jk   = straight-line distance from j's start to k                         [m]
//   c_k    = base_reward_k * exp(-d_jk / distance_scale_m_k)        (eq. 23)     [reward]
//            (the paper's e^{-d_k} with d_k in units of distance_scale_m, default 1 km)
//   zeta_k = 1-based position of k in j's path p_j
//   tau_k  = d_jk / v_j + sum of service_time_s of the zeta_k - 1 tasks before k  [s]
//            (eq. 24 with a per-task delta; with one delta for all tasks it is exactly
//            d_k / v_j + (zeta_k - 1) * delta)
//   S_j    = sum_k phi^{tau_k} c_k                                    (eq. 22)
// phi is the scenario's discount per second. A task reached after its deadline (tau_k >
// deadline_s) scores nothing, and insertion never makes a task late: a position that would push
// any task of the path (the new one included) past its deadline is not a candidate.
//
// Diminishing marginal gain (DMG), the property CBBA's convergence and its equality with the
// sequential greedy allocation rest on: for every path p, every task k and every task c,
//     gain(k | p) >= gain(k | p (+) c)        where (+) is best-position insertion,
// with gain clamped at 0 ("no bid"). Proof sketch: write w_k = c_k phi^{d_jk/v_j} and
// rho_i = phi^{service_time_i}, so S(p) = sum_z w_{p_z} prod_{i<z} rho_{p_i}. Inserting c before
// k's position scales k's gain by rho_c <= 1; inserting c after it subtracts (1 - rho_k) times
// c's own (non-negative) marginal gain; and removing c only makes tasks earlier, so a position
// that is deadline-feasible with c is feasible without it. Reading d_k as the length of a flown
// tour instead would not be DMG (a task next to one already in the bundle becomes cheaper).
#pragma once

#include <span>
#include <vector>

#include "agent/allocation/bid.hpp"
#include "agent/scenario/scenario.hpp"

namespace tacc::agent {

// The scoring view of one agent. Immutable after construction; thread-compatible.
class Scorer {
 public:
  Scorer(const Scenario& scenario, int agent);

  int agent() const { return agent_; }
  int capacity() const { return capacity_; }
  int num_tasks() const { return static_cast<int>(weight_.size()); }

  // S_j of eq. 22 for a path of task indices in execution order.
  double path_score(std::span<const int> path) const;
  // tau of the task at path[index], s.
  double arrival_time_s(std::span<const int> path, int index) const;

  struct Insertion {
    double gain = 0.0;  // S(path with task) - S(path); meaningful only if feasible
    int position = -1;  // index in the new path; -1: no deadline-feasible position
    bool feasible() const { return position >= 0; }
  };
  // Best position for `task` (not in `path`); ties go to the earliest position.
  Insertion best_insertion(std::span<const int> path, int task) const;

 private:
  int agent_;
  int capacity_;
  std::vector<double> weight_;            // w_k = c_k * phi^{d_jk / v_j}
  std::vector<double> travel_s_;          // d_jk / v_j
  std::vector<double> service_s_;         // delta_k
  std::vector<double> service_discount_;  // rho_k = phi^{delta_k}
  std::vector<double> deadline_s_;        // +inf when none
  double discount_;
};

}  // namespace tacc::agent
