// CBBA phase 1: bundle construction and release (Choi, Brunet, How 2009, Algorithm 3 and eq. 6),
// shared by CBBA and ACBBA.
#pragma once

#include <vector>

#include "agent/allocation/consensus_rules.hpp"
#include "agent/allocation/scoring.hpp"

namespace tacc::agent {

// An agent's bundle b (tasks in the order they were added) and path p (execution order).
struct Bundle {
  std::vector<int> tasks;  // b
  std::vector<int> path;   // p, a permutation of b
  std::vector<Bid> bids;   // the bid announced for tasks[n] when it was added (warped, see below)
  bool contains(int task) const;
};

// Can-win test: agent `agent` with marginal gain `gain` wins a task whose current belief is `b`
// iff gain > y, or gain == y and agent has the lower id (ties go to the lower agent id).
bool can_win(Bid gain, int agent, const TaskBelief& b);

// Greedy growth to capacity: repeatedly adds the task of largest marginal gain (best-position
// insertion, quantised) among those the agent can win, ties to the lower task id; sets the
// belief of each added task to (agent, bid) and calls on_bid(task) for it. A task with no
// deadline-feasible position or a gain <= 0 is never bid on.
//   The bid: with the path reading (Scorer::warps_bids()), the warped bid of Johnson, Choi,
// Ponda, How (CDC 2012), min(marginal gain, every bid before it in the bundle), used both in
// the can-win test and as the announced bid, so that bids never increase along a bundle (why:
// agent/allocation/scoring.hpp). With the start reading, the marginal gain itself (DMG makes
// warping unnecessary there, and the bids stay those of before issue 10).
template <typename OnBid>
void build_bundle(const Scorer& scorer, Bundle& bundle, std::vector<TaskBelief>& beliefs,
                  OnBid&& on_bid);

// Release: finds the first bundle task the agent no longer wins; that task keeps the belief it
// has (someone else's bid), and every task added after it is removed and reset (no winner, bid
// 0), with on_reset(task) called for each. Returns the number of tasks removed (0: nothing was
// outbid).
template <typename OnReset>
int release_outbid(int agent, Bundle& bundle, std::vector<TaskBelief>& beliefs, OnReset&& on_reset);

}  // namespace tacc::agent

#include "agent/allocation/bundle_impl.hpp"
