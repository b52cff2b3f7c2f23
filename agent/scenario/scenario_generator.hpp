// Random scenarios for tests and benchmarks: n agents, m tasks, a square map, one seed.
#pragma once

#include <cstdint>

#include "agent/scenario/scenario.hpp"

namespace tacc::agent {

struct GeneratorOptions {
  int num_agents = 5;
  int num_tasks = 10;
  double side_m = 4000.0;
  uint64_t seed = 1;
  int capacity = 0;  // 0: ceil(1.5 * m / n) (at most kMaxCapacity), so that it is not binding alone
  double speed_mps = 20.0;
  double discount = 0.995;  // per second
  double service_time_s = 30.0;
  double deadline_fraction = 0.0;  // share of tasks that get a deadline
  int episode_frames = 400;
};

// All positions fixed (the schema message has no regions), uniformly drawn from the map.
idl::Scenario generate_scenario(const GeneratorOptions& options);

}  // namespace tacc::agent
