// The contextual bandit the learners are tested on: each decision sees x ~ U[0, 1] (observation
// feature 0); transmitting earns reward x - shift and costs 1. Decisions are spread over
// `agents` agents, one joint step per `agents` decisions, one-step trajectories.
#pragma once

#include <vector>

#include "trainer/rl/mocpo.hpp"

namespace tacc::trainer::testing {

inline agent::Observation obs(double x) {
  agent::Observation o = agent::Observation::Zero();
  o(0) = x;
  return o;
}

inline std::vector<std::vector<Step>> play(const Mocpo& m, Rng& rng, int n, double shift = 0.0,
                                           int agents = 1) {
  std::vector<std::vector<Step>> t;
  for (int i = 0; i < n; ++i) {
    Step s;
    Decision& d = s.decision;
    d.agent = i % agents;
    d.frame = i / agents + 1;
    d.observation = obs(rng.uniform());
    d.action = m.policy().decide(d.observation, rng, false);
    d.log_prob = m.log_prob(d.observation, d.action);
    d.value = m.value(d.observation);
    d.cost_value = m.cost_value(d.observation);
    d.cost = d.action ? 1.0 : 0.0;
    s.reward = d.action ? d.observation(0) - shift : 0.0;
    s.last = true;
    t.push_back({s});
  }
  return t;
}

}  // namespace tacc::trainer::testing
