#include "launch/experiments/sar_flight.hpp"

#include <algorithm>
#include <limits>

namespace tacc::launch {

SarOutcome fly_allocation(const agent::Scenario& s, const idl::RunSummary& sum, double start_s) {
  SarOutcome o;
  o.holders.assign(s.num_tasks(), 0);
  o.first_arrival.assign(s.num_tasks(), std::numeric_limits<double>::infinity());
  for (const auto& a : sum.assignments()) {
    if (a.agent() < 0 || a.agent() >= s.num_agents()) continue;
    const agent::AgentSpec& u = s.agents[a.agent()];
    agent::Vec2 at = u.start;
    double t = start_s;
    for (int k : a.path()) {
      if (k < 0 || k >= s.num_tasks()) continue;
      const agent::TaskSpec& task = s.tasks[k];
      t += agent::distance(at, task.position) / u.speed_mps;
      Visit v{a.agent(), k, t, t + task.service_time_s};
      t = v.leave_s;
      at = task.position;
      o.visits.push_back(v);
      ++o.holders[k];
      o.first_arrival[k] = std::min(o.first_arrival[k], v.arrive_s);
      o.makespan_s = std::max(o.makespan_s, v.leave_s);
    }
  }
  for (int k = 0; k < s.num_tasks(); ++k) {
    if (o.holders[k] == 0) ++o.unassigned;
    if (o.holders[k] > 1) ++o.conflict_points;
    if (o.holders[k] > 0) ++o.served;
    if (s.tasks[k].deadline_s) {
      ++o.with_deadline;
      if (o.first_arrival[k] <= *s.tasks[k].deadline_s) ++o.served_by_deadline;
    }
  }
  o.conflict_free = o.conflict_points == 0;
  o.lost_nodes = sum.lost_nodes_size();
  o.overhead = sum.metrics().overhead_bytes_per_step();
  o.valid = sum.valid();
  o.failed = sum.failed();
  o.invalid_reasons.assign(sum.invalid_reasons().begin(), sum.invalid_reasons().end());
  return o;
}

}  // namespace tacc::launch
