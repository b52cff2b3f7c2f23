// The Bernoulli gate's arithmetic, the one copy for the agent and the trainer: the actor's output
// is the logit z of p = P(transmit); the agent draws its action from p, the trainer differentiates
// log pi(a | z). Pure functions (draw() advances the caller's Rng).
#pragma once

#include <algorithm>
#include <cmath>

#include "agent/common/random.hpp"

namespace tacc::agent::bernoulli {

inline double sigmoid(double z) { return 1.0 / (1.0 + std::exp(-z)); }
// log sigmoid(z), without overflow for large |z|.
inline double log_sigmoid(double z) {
  return z >= 0 ? -std::log1p(std::exp(-z)) : z - std::log1p(std::exp(z));
}
// log pi(action | z).
inline double log_prob(double z, bool action) { return action ? log_sigmoid(z) : log_sigmoid(-z); }
// H(p) in nats.
inline double entropy(double p) {
  return -(p * std::log(std::max(p, 1e-12)) + (1 - p) * std::log(std::max(1 - p, 1e-12)));
}
// KL(p || q).
inline double kl(double p, double q) {
  p = std::clamp(p, 1e-12, 1 - 1e-12);
  q = std::clamp(q, 1e-12, 1 - 1e-12);
  return p * std::log(p / q) + (1 - p) * std::log((1 - p) / (1 - q));
}

// The gate's action at P(transmit) = p: a draw (one uniform from `rng`), or, when greedy, the
// more likely action (transmit on a tie; `rng` untouched).
inline bool draw(double p, Rng& rng, bool greedy) { return greedy ? p >= 0.5 : rng.uniform() < p; }
// log P(action) at P(transmit) = p, floored at 1e-300 (a greedy gate may take an action of
// probability 0).
inline double log_prob_of(double p, bool action) {
  return std::log(std::max(action ? p : 1 - p, 1e-300));
}

}  // namespace tacc::agent::bernoulli
