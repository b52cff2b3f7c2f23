// What the learner's updates work on: the training samples of an iteration (one per decision,
// after GAE, Mocpo::prepare) and the statistics an update reports.
#pragma once

#include <cstdint>

#include "agent/gate/features.hpp"

namespace tacc::trainer {

// One training sample after GAE.
struct Sample {
  agent::Observation observation;
  bool action = false;
  double log_prob = 0.0;
  double cost = 0.0;  // scaled a * E of the decision
  double advantage = 0.0, cost_advantage = 0.0;
  double ret = 0.0, cost_ret = 0.0;
  int agent = 0;      // who decided
  int64_t joint = 0;  // (episode, frame): the decisions taken in the same joint step share it
  int episode = 0;    // the iteration's episode it came from
};

struct UpdateStats {
  double mean_cost = 0.0;  // J_c of the batch (scaled)
  double lambda = 0.0;     // after the update
  double actor_loss = 0.0, critic_loss = 0.0, penalty_loss = 0.0;
  double approx_kl = 0.0, entropy = 0.0;
  int samples = 0;
};

}  // namespace tacc::trainer
