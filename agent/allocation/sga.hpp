// Centralised sequential greedy allocation (SGA), the reference CBBA is checked against: under
// DMG scoring, CBBA over a connected, reliable network converges to exactly this allocation
// (Choi, Brunet, How 2009, Section IV-C).
#pragma once

#include <vector>

#include "agent/allocation/bundle.hpp"
#include "agent/scenario/scenario.hpp"

namespace tacc::agent {

// Repeatedly assigns the (agent, task) pair of largest quantised marginal gain (best-position
// insertion, deadline-feasible, > 0), ties to the lower agent id, then the lower task id, until
// no agent with spare capacity can gain from any unassigned task. One Bundle per agent.
std::vector<Bundle> sequential_greedy(const Scenario& scenario);

}  // namespace tacc::agent
