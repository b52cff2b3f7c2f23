// The Bernoulli gate's arithmetic, shared by MOCPO and the baselines: the gate's output is the
// logit z of P(transmit).
#pragma once

#include <algorithm>
#include <cmath>

namespace tacc::trainer::bernoulli {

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

}  // namespace tacc::trainer::bernoulli
