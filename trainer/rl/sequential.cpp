#include "trainer/rl/sequential.hpp"

#include <algorithm>
#include <cmath>

#include "agent/common/random.hpp"
#include "agent/gate/bernoulli.hpp"
#include "trainer/rl/baselines.hpp"

namespace tacc::trainer {

namespace sequential {

std::vector<double> logits(const agent::GatePolicy& policy, const std::vector<Sample>& samples,
                           const std::vector<size_t>& idx) {
  agent::Mlp::Workspace ws;
  std::vector<double> z(idx.size());
  for (size_t i = 0; i < idx.size(); ++i)
    z[i] = policy.actor().forward(policy.normalize(samples[idx[i]].observation), ws);
  return z;
}

std::unordered_map<int, std::vector<size_t>> by_agent(const std::vector<Sample>& samples) {
  std::unordered_map<int, std::vector<size_t>> out;
  for (size_t i = 0; i < samples.size(); ++i) out[samples[i].agent].push_back(i);
  return out;
}

void add_log_ratios(const agent::GatePolicy& policy, const std::vector<Sample>& samples,
                    const std::vector<size_t>& idx, JointLogRatios* joint_log_ratio) {
  const std::vector<double> z = logits(policy, samples, idx);
  for (size_t i = 0; i < idx.size(); ++i) {
    const Sample& s = samples[idx[i]];
    (*joint_log_ratio)[s.joint] += agent::bernoulli::log_prob(z[i], s.action) - s.log_prob;
  }
}

double factor_of(const Sample& s, const JointLogRatios& joint_log_ratio) {
  const auto it = joint_log_ratio.find(s.joint);
  return it == joint_log_ratio.end() ? 1.0 : std::exp(std::clamp(it->second, -20.0, 20.0));
}

}  // namespace sequential

std::vector<int> agent_order(const std::vector<Sample>& samples, Rng& rng) {
  std::vector<int> agents;
  for (const Sample& s : samples) agents.push_back(s.agent);
  std::sort(agents.begin(), agents.end());
  agents.erase(std::unique(agents.begin(), agents.end()), agents.end());
  for (size_t i = agents.size(); i > 1; --i) std::swap(agents[i - 1], agents[rng.below(i)]);
  return agents;
}

}  // namespace tacc::trainer
