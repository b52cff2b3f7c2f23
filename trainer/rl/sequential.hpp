// What the sequential baselines (A2PO, HATRPO, MACPO: trainer/rl/baselines.hpp) share: agents
// updated one after another on the shared gate, each sample's advantage weighted by the factor M
// of the agents updated before it in the same joint step. Internal to trainer/rl.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "agent/gate/gate_policy.hpp"
#include "trainer/rl/sample.hpp"

namespace tacc::trainer::sequential {

// log M of each joint step (Sample::joint): the summed log-ratios of the agents updated so far.
using JointLogRatios = std::unordered_map<int64_t, double>;

// The logits of the gate for samples[idx[i]] (with its normalisation), in double precision.
std::vector<double> logits(const agent::GatePolicy& policy, const std::vector<Sample>& samples,
                           const std::vector<size_t>& idx);

// The samples of each agent.
std::unordered_map<int, std::vector<size_t>> by_agent(const std::vector<Sample>& samples);

// After an agent's update: its samples' log-ratios join the products of their joint steps.
void add_log_ratios(const agent::GatePolicy& policy, const std::vector<Sample>& samples,
                    const std::vector<size_t>& idx, JointLogRatios* joint_log_ratio);

// M of sample s: exp of its joint step's log-ratio (clamped to [-20, 20]), 1 before any.
double factor_of(const Sample& s, const JointLogRatios& joint_log_ratio);

}  // namespace tacc::trainer::sequential
