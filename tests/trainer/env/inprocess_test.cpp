#include "trainer/env/inprocess.hpp"

#include <gtest/gtest.h>

#include "agent/scenario/scenario.hpp"

namespace tacc::trainer {
namespace {

idl::Scenario sar() {
  auto f = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) +
                                     "/launch/scenarios/sar_10uav_20tasks.json");
  EXPECT_TRUE(f.ok());
  return *f;
}

TEST(InProcess, EpisodesAreAPureFunctionOfSeedAndPolicy) {
  const auto s = sar();
  const auto policy = agent::GatePolicy::initial({agent::kObservationSize, 16, 2}, 3);
  const auto a = run_episode(s, 5, policy, false), b = run_episode(s, 5, policy, false);
  const auto c = run_episode(s, 6, policy, false);
  ASSERT_FALSE(a.decisions.empty());
  ASSERT_EQ(a.decisions.size(), b.decisions.size());
  for (size_t i = 0; i < a.decisions.size(); ++i) {
    EXPECT_EQ(a.decisions[i].frame, b.decisions[i].frame);
    EXPECT_EQ(a.decisions[i].action, b.decisions[i].action);
    EXPECT_EQ(a.decisions[i].observation, b.decisions[i].observation);
  }
  EXPECT_EQ(a.reward, b.reward);
  EXPECT_NE(a.reward, c.reward);
  EXPECT_EQ(a.reward.size(), 137u);  // frames 1..136 plus the unused index 0
  // Decisions carry their cost: bytes put on the channel when transmitting.
  for (const auto& d : a.decisions) EXPECT_EQ(d.action, d.cost > 0);
}

TEST(InProcess, AGreedyGateThatNeverTransmitsLeavesTheConflicts) {
  const auto s = sar();
  auto policy = agent::GatePolicy::initial({agent::kObservationSize, 4, 1}, 1);
  Eigen::VectorXd p = policy.actor().parameters();
  p.setZero();
  p(p.size() - 1) = -20.0;  // output bias: P(transmit) ~ 2e-9
  ASSERT_TRUE(policy.mutable_actor().set_parameters(p).ok());
  const auto silent = run_episode(s, 5, policy, true);
  EXPECT_EQ(silent.bytes_per_frame, 0.0);
  EXPECT_FALSE(silent.converged);
  EXPECT_GT(silent.conflict_ratio, 0.0);
  // eq. 3 telescopes: its episode sum is minus the conflicts left at the end. The conflicts reward
  // charges every frame spent in conflict.
  const auto charged = run_episode(s, 5, policy, true, 0, RewardKind::kConflicts);
  EXPECT_LT(charged.mean_reward, silent.mean_reward * 10);
  for (double r : charged.reward) EXPECT_LE(r, 0.0);
}

// The observation carries the event gate's signals: a hand-set policy "transmit iff
// changed_since_send or refresh_progress = 1" (features 8 and 9) makes, greedily, exactly the event
// gate's choices, frame for frame.
TEST(InProcess, APolicyOnTheSendFeaturesReproducesTheEventGate) {
  const auto s = sar();
  auto policy = agent::GatePolicy::initial({agent::kObservationSize, 1, 1}, 1);
  // Parameters: W0 (1 x 12), b0, W1 (1 x 1), b1. The hidden unit is positive iff
  // 10 changed + 10 refresh_progress > 9.5; the output saturates the sigmoid either way.
  Eigen::VectorXd p = Eigen::VectorXd::Zero(policy.actor().parameters().size());
  p(8) = 10.0;
  p(9) = 10.0;
  p(agent::kObservationSize) = -9.5;
  p(agent::kObservationSize + 1) = 100.0;
  ASSERT_TRUE(policy.mutable_actor().set_parameters(p).ok());
  agent::GateOptions learned;
  learned.kind = agent::GateKind::kPolicy;
  learned.policy = std::make_shared<const agent::GatePolicy>(policy);
  learned.greedy = true;
  agent::GateOptions event;
  event.kind = agent::GateKind::kEvent;
  for (uint64_t seed : {5, 6}) {
    const auto a = run_gated_episode(s, seed, learned), b = run_gated_episode(s, seed, event);
    EXPECT_EQ(a.reward, b.reward) << "seed " << seed;
    EXPECT_EQ(a.bytes_per_frame, b.bytes_per_frame) << "seed " << seed;
    EXPECT_GT(a.bytes_per_frame, 0.0);
    EXPECT_EQ(a.convergence_frame, b.convergence_frame) << "seed " << seed;
  }
}

}  // namespace
}  // namespace tacc::trainer
