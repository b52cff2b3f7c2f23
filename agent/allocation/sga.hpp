// Centralised sequential greedy allocation (SGA), the reference CBBA is checked against: under
// DMG scoring, CBBA over a connected, reliable network converges to exactly this allocation
// (Choi, Brunet, How 2009, Section IV-C). With the path reading the bids are warped as in
// build_bundle (bundle.hpp), and this is the sequential greedy on those warped bids; CBBA returns
// it on 199 of the 200 oracle scenarios (allocation_oracle_test.cpp says why not always).
#pragma once

#include <vector>

#include "agent/allocation/bundle.hpp"
#include "agent/scenario/scenario.hpp"

namespace tacc::agent {

// Repeatedly assigns the (agent, task) pair of largest bid, where an agent's bid for a task is
// its quantised marginal gain (best-position insertion, deadline-feasible, > 0), warped with the
// path reading (capped by the bids already in its bundle); ties go to the lower agent id, then
// the larger marginal gain, then the lower task id (the order in which build_bundle and the
// can-win test break them). Stops when no agent with spare capacity can bid on any unassigned
// task. One Bundle per agent, with the bids as announced.
std::vector<Bundle> sequential_greedy(const Scenario& scenario);

}  // namespace tacc::agent
