// A UAV flying its path in order at its speed in straight legs from its start at time 0, serving
// each task for its service time (the flight model of launch/experiments/sar_flight): what it
// earns and which tasks it reaches late. An oracle independent of the Scorer, shared by the scoring
// and allocation-oracle tests.
#pragma once

#include <cmath>
#include <vector>

#include "agent/scenario/scenario.hpp"

namespace tacc::agent::testing {

struct Flight {
  double reward = 0.0;
  int late = 0;
  std::vector<double> arrival_s;
};

// `path` is any sequence of task indices (std::vector<int>, a protobuf RepeatedField, ...).
template <typename Path = std::vector<int>>
Flight fly(const Scenario& s, int agent, const Path& path) {
  Flight f;
  Vec2 at = s.agents[agent].start;
  double t = 0.0, d = 0.0;
  for (int k : path) {
    const TaskSpec& task = s.tasks[k];
    const double leg = distance(at, task.position);
    d += leg;
    t += leg / s.agents[agent].speed_mps;
    f.arrival_s.push_back(t);
    if (task.deadline_s && t > *task.deadline_s)
      ++f.late;
    else
      f.reward += std::pow(s.discount, t) * task.base_reward * std::exp(-d / task.distance_scale_m);
    t += task.service_time_s;
    at = task.position;
  }
  return f;
}

}  // namespace tacc::agent::testing
