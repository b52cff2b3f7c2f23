// Search-and-rescue scoring (paper eq. 22-24) and best-position insertion.
//
// How we read the paper. For agent j and its path p_j = (p_1, ..., p_n) (execution order):
//   d_k    = the distance j flies to arrive at k                                         [m]
//   c_k    = base_reward_k * exp(-d_k / distance_scale_m_k)                 (eq. 23)   [reward]
//            (the paper's e^{-d_k} with d_k in units of distance_scale_m, default 1 km)
//   zeta_k = 1-based position of k in p_j
//   tau_k  = d_k / v_j + sum of service_time_s of the zeta_k - 1 tasks before k          [s]
//            (eq. 24 with a per-task delta; with one delta for all tasks it is exactly
//            d_k / v_j + (zeta_k - 1) * delta)
//   S_j    = sum_k phi^{tau_k} c_k                                          (eq. 22)
// phi is the scenario's discount per second. A task reached after its deadline (tau_k >
// deadline_s) scores nothing, and insertion never makes a task late: a position that would push
// any task of the path (the new one included) past its deadline is not a candidate.
//
// d_k has two readings, the scenario's `reward.distance` (Scenario::distance_reading):
//
// "path" (the default, the paper's: "the distance traveled by agent j to arrive at target k",
// "the time when agent j arrives at task k along the allocated path"): d_k is the length of the
// tour start -> p_1 -> ... -> k, in straight legs. tau_k is then exactly when the UAV arrives if
// it flies its path in order at v_j and serves each task for its service time, so a planned path
// flown has no late task and earns exactly S_j (arrival_time_s() adds the legs in flight order,
// leg by leg, as the flight model of launch/experiments/sar_flight does).
//   This score does NOT have diminishing marginal gain (DMG): a task already in the path can make
// another cheaper to fit in. One UAV at (0,0), phi = 1, no service time, path [a] with a at
// (2000,0): inserting k at (1000,1000) gains 0.167 (k costs a 828 m detour); once c at
// (1000,900) is in the path, [c, a], k between c and a costs a 169 m detour and gains 0.225
// (tested). So gain(k | p (+) c) > gain(k | p) happens. CBBA's guarantees (Choi, Brunet, How
// 2009: convergence, and the sequential greedy's allocation over a reliable network) rest on
// DMG: holding more never makes an agent bid more for a task, so no agent is outbid by a bid
// that exists only because of a task its bidder will lose. Here an agent holding c can bid more
// for k than it would without c, lose c, and release k after others have already reacted to
// the inflated bid. The fix is bid warping (Johnson, Choi, Ponda, How, "Allowing
// non-submodular score functions in distributed task allocation", CDC 2012), done in
// build_bundle (bundle.hpp): the bid an agent *announces* for the task it adds, and tests with
// can_win, is
//     y = min(marginal gain, the bids before it in its bundle),
// so announced bids never increase along a bundle, whatever the score: the property the
// convergence argument uses, which Johnson et al. show is enough for CBBA to converge with any
// score function. The consensus tables are unchanged; the agent still adds the task of largest
// marginal gain it can win (the warped bid is a non-decreasing function of the gain), and what
// a path is worth (S_j, eq. 1, every summary) is still the true path score. The price: a
// warped bid understates what a task is worth to its bundle, so the allocation can be worse than
// one built on true gains; it is never late. Measured (tests/channel_emulator/engine/
// allocation_oracle_test.cpp): CBBA and ACBBA converge conflict-free on every oracle scenario,
// and CBBA equals the sequential greedy on the same warped bids (sga.hpp) on 199 of 200 (the
// exception, a transient stale bid, is explained there).
//
// "start" (the reading used before issue 10, kept so that old results reproduce bit for bit):
// d_k is the straight-line distance from j's start to k, whatever the path; tau_k uses that d_k.
// A flown tour is longer, so such a plan flown can arrive late and earn less than S_j says. This
// score is DMG: for every path p and tasks k, c, gain(k | p) >= gain(k | p (+) c) with gains
// clamped at 0. (Write w_k = c_k phi^{d_jk/v_j} and rho_i = phi^{service_time_i}, so S(p) =
// sum_z w_{p_z} prod_{i<z} rho_{p_i}. Inserting c before k's position scales k's gain by rho_c <=
// 1; inserting c after it subtracts (1 - rho_k) times c's own non-negative marginal gain; and
// removing c only makes tasks earlier, so a position deadline-feasible with c is feasible
// without it.) Bids are not warped in this reading (they are the plain marginal gains, as
// before) and position ties go to the earliest position, as before.
//
// Ties between insertion positions (path reading): the largest gain; among gains equal to 1e-12
// relative, the shorter flown tour; then the later position (appending rather than pushing tasks
// already planned later).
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
  DistanceReading reading() const { return reading_; }
  // Whether bundle construction warps the bids it announces (the path reading; see above).
  bool warps_bids() const { return reading_ == DistanceReading::kPath; }

  // S_j of eq. 22 for a path of task indices in execution order.
  double path_score(std::span<const int> path) const;
  // tau of the task at path[index], s: with the path reading, when the UAV flying the path from
  // its start arrives there.
  double arrival_time_s(std::span<const int> path, int index) const;
  // Length of the tour start -> path[0] -> ... -> path.back(), m (whatever the reading).
  double tour_length_m(std::span<const int> path) const;

  struct Insertion {
    double gain = 0.0;  // S(path with task) - S(path); meaningful only if feasible
    int position = -1;  // index in the new path; -1: no deadline-feasible position
    bool feasible() const { return position >= 0; }
  };
  // Best position for `task` (not in `path`). Ties: see the header comment (start reading: the
  // earliest position).
  Insertion best_insertion(std::span<const int> path, int task) const;

  // A path flown once, for many best_insertion() calls on it (bundle construction tries every
  // task on the same path). Filled by prepare(); valid for this Scorer only.
  struct PreparedPath {
    std::vector<int> path;
    std::vector<double> leg_m;  // leg_m[i]: from path[i-1] (or the start) to path[i]
    std::vector<double> d_m;    // tour length on arrival at path[i]
    std::vector<double> t_s;    // arrival time at path[i]
    std::vector<double> value;  // path[i]'s term of S_j (0 if late)
    std::vector<double> tail;   // tail[i] = sum of value[i..n)
  };
  void prepare(std::span<const int> path, PreparedPath* out) const;
  // The same as best_insertion(prepared.path, task), bit for bit.
  Insertion best_insertion(const PreparedPath& prepared, int task) const;

 private:
  Insertion best_insertion_start(std::span<const int> path, int task) const;
  Insertion best_insertion_path(const PreparedPath& p, int task) const;
  // The path reading's term of task k reached after flying d_m at time tau_s (0 if late):
  // base_reward * exp(-d_m / distance_scale_m) * phi^tau_s.
  double term(int k, double d_m, double tau_s) const;
  double leg_m(int from, int to) const;  // from = -1: the start

  int agent_;
  int capacity_;
  DistanceReading reading_;
  double discount_;
  double log_discount_;  // ln phi
  double speed_mps_;
  Vec2 start_;
  std::vector<Vec2> position_;            // task positions
  std::vector<double> start_distance_m_;  // d_jk, straight from the start
  std::vector<double> base_reward_;
  std::vector<double> distance_scale_m_;
  std::vector<double> weight_;            // start reading: w_k = c_k * phi^{d_jk / v_j}
  std::vector<double> travel_s_;          // d_jk / v_j
  std::vector<double> service_s_;         // delta_k
  std::vector<double> service_discount_;  // rho_k = phi^{delta_k}
  std::vector<double> deadline_s_;        // +inf when none
};

}  // namespace tacc::agent
