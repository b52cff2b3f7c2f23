// Small hand-made scenarios shared by the agent tests.
#pragma once

#include "agent/scenario/scenario.hpp"

namespace tacc::agent::testing {

// Two agents (at 0 and 1500 m, 10 m/s, capacity 1), one task at 1000 m between them: agent 1 is
// closer, so it wins it.
inline Scenario two_agents_one_task() {
  Scenario s;
  s.side_m = 10000;
  s.discount = 0.99;
  s.agents.push_back({0, {0, 0}, 10.0, 1});
  s.agents.push_back({1, {1500, 0}, 10.0, 1});
  TaskSpec t;
  t.position = {1000, 0};
  s.tasks.push_back(t);
  return s;
}

}  // namespace tacc::agent::testing
