// The search-and-rescue study's flight model (section V, Fig. 5): the allocation the swarm holds
// when the budget is spent is flown. Each UAV leaves its start at `start_s`, flies its path in
// order at its speed in straight lines and serves each survivor for the survivor's service time; a
// survivor on several paths (a path conflict point) counts as served by the first to arrive, and
// is served by its deadline if that first arrival is no later than the deadline. With the path
// reading of eq. 22-24 (agent/allocation/scoring.hpp, the default) the allocator plans on this
// very flight from time 0, so a conflict-free allocation flown from start_s = 0 has no late
// survivor; flown from start_s = B, a survivor planned with less than B of slack is late. With
// the start reading the allocator's deadline check uses direct distances from the start, the
// flown tour is longer, and a survivor can be late although its allocation was feasible.
#pragma once

#include <string>
#include <vector>

#include "agent/scenario/scenario.hpp"
#include "idl/run_summary.pb.h"

namespace tacc::launch {

// One UAV's stop: the survivor it serves and when (seconds from the start of the study).
struct Visit {
  int agent = 0, task = 0;
  double arrive_s = 0.0, leave_s = 0.0;
};

// One run of the study: the allocation of one gate at one budget, flown.
struct SarOutcome {
  std::string gate;  // the table's name for it: acbba, tacc
  double budget_s = 0;
  int frames = 0;
  bool conflict_free = false;
  int conflict_points = 0;  // survivors on more than one path
  int unassigned = 0;
  int with_deadline = 0, served_by_deadline = 0;
  int served = 0;           // survivors some UAV reaches
  double makespan_s = 0.0;  // when the last survivor is served
  int lost_nodes = 0;
  double overhead = 0.0;  // bytes per frame during the budget
  // The run's verdict (summary.json): a failed run is not a result, whatever its figures say.
  bool valid = true, failed = false;
  std::vector<std::string> invalid_reasons;
  std::vector<Visit> visits;          // every UAV's, in path order
  std::vector<int> holders;           // per task: how many paths hold it
  std::vector<double> first_arrival;  // per task; infinity if no path holds it
};

// Flies `summary`'s assignments over `s`, leaving at `start_s` (the budget spent on communication
// and scheduling), and carries the summary's verdict. Assignments of unknown agents and path
// entries of unknown tasks are skipped.
// gate, budget_s and frames are left for the caller.
SarOutcome fly_allocation(const agent::Scenario& s, const idl::RunSummary& summary, double start_s);

}  // namespace tacc::launch
