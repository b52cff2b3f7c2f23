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
  // Decisions carry their cost: bytes put on the channel when transmitting, and a held-back
  // decision the safety floor overruled carries the floor's message.
  for (const auto& d : a.decisions) {
    if (d.action) {
      EXPECT_GT(d.cost, 0);
    }
  }
}

// A gate whose output bias is -20 whatever the observation: P(transmit) ~ 2e-9.
agent::GatePolicy silent_policy() {
  auto policy = agent::GatePolicy::initial({agent::kObservationSize, 4, 1}, 1);
  Eigen::VectorXd p = policy.actor().parameters();
  p.setZero();
  p(p.size() - 1) = -20.0;
  EXPECT_TRUE(policy.mutable_actor().set_parameters(p).ok());
  return policy;
}

TEST(InProcess, AGreedyGateThatNeverTransmitsLeavesTheConflictsWithoutTheSafetyFloor) {
  auto s = sar();
  s.mutable_nodes()->set_floor_rounds(0);
  const auto policy = silent_policy();
  const auto silent = run_episode(s, 5, policy, true);
  EXPECT_EQ(silent.bytes_per_frame, 0.0);
  EXPECT_FALSE(silent.converged);
  EXPECT_GT(silent.conflict_ratio, 0.0);
  // eq. 3 telescopes: its episode sum is minus the conflicts left at the end. The conflicts reward
  // charges every frame spent in conflict.
  const auto charged = run_episode(s, 5, policy, true, 0, RewardKind::kConflicts);
  EXPECT_LT(charged.mean_reward, silent.mean_reward * 10);
  for (double r : charged.reward) EXPECT_LE(r, 0.0);
  // With the floor (the default) the same silent gate is overruled: the protocol's repair goes
  // out, is paid for as overhead and charged to the decisions that held back.
  s.mutable_nodes()->clear_floor_rounds();
  const auto floored = run_episode(s, 5, policy, true);
  EXPECT_GT(floored.bytes_per_frame, 0.0);
  EXPECT_LT(floored.mean_conflict_ratio, silent.mean_conflict_ratio);
  double cost = 0;
  for (const auto& d : floored.decisions) {
    EXPECT_FALSE(d.action);
    cost += d.cost;
  }
  EXPECT_GT(cost, 0.0);
}

// conflict-time is conflict-share less 1 in every frame that ends with a conflict: a last
// conflict that stands costs a whole unit per frame, however large the swarm.
TEST(InProcess, TheConflictTimeRewardChargesEveryFrameInConflict) {
  auto s = sar();
  s.mutable_nodes()->set_floor_rounds(0);
  const auto policy = silent_policy();
  const auto share = run_episode(s, 5, policy, true, 0, RewardKind::kConflictShare);
  const auto time = run_episode(s, 5, policy, true, 0, RewardKind::kConflictTime);
  ASSERT_EQ(share.reward.size(), time.reward.size());
  int in_conflict = 0;
  for (size_t f = 0; f < share.reward.size(); ++f) {
    const bool conflict = share.reward[f] < 0;  // a conflict ratio > 0
    in_conflict += conflict;
    EXPECT_DOUBLE_EQ(time.reward[f], share.reward[f] - (conflict ? 1.0 : 0.0)) << f;
  }
  EXPECT_GT(in_conflict, 0);
  EXPECT_NEAR(time.mean_reward, share.mean_reward - in_conflict, 1e-9);
  EXPECT_EQ(*parse_reward("conflict-time"), RewardKind::kConflictTime);
  EXPECT_STREQ(to_string(RewardKind::kConflictTime), "conflict-time");
}

// Issue 12's deadlock: the gate trained on swarm_30uav, greedy, on 50 UAVs and 100 tasks
// (launch/scenarios/holdout/h_50uav_100tasks.json) never repairs a lost message: without the
// floor 7 of seeds 1-20 (2, 4, 6, 8, 13, 17, 20; the issue's own copy of the file named others)
// end their 1200 frames with one task held by two agents. The safety floor makes them converge.
TEST(InProcess, TheSafetyFloorRepairsTheLearnedGatesDeadlockAt50Uavs) {
  auto file = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) +
                                        "/launch/scenarios/holdout/h_50uav_100tasks.json");
  ASSERT_TRUE(file.ok()) << file.error().message;
  auto gate = agent::parse_gate("policy:" + std::string(TACC_SOURCE_DIR) +
                                "/launch/policies/swarm_30uav.pb");
  ASSERT_TRUE(gate.ok()) << gate.error().message;
  gate->greedy = true;
  idl::Scenario without = *file;
  without.mutable_nodes()->set_floor_rounds(0);
  const std::vector<uint64_t> seeds = {2, 4, 6, 8};
  std::vector<EpisodeOutcome> off(seeds.size()), on(seeds.size());
  parallel_for(static_cast<int>(seeds.size()) * 2, 2, [&](int i) {
    const size_t k = static_cast<size_t>(i / 2);
    if (i % 2 == 0)
      off[k] = run_gated_episode(without, seeds[k], *gate);
    else
      on[k] = run_gated_episode(*file, seeds[k], *gate);
  });
  for (size_t k = 0; k < seeds.size(); ++k) {
    EXPECT_EQ(off[k].frames, 1200);
    EXPECT_FALSE(off[k].converged) << "seed " << seeds[k];
    EXPECT_GT(off[k].conflict_ratio, 0.0) << "seed " << seeds[k];
    EXPECT_TRUE(on[k].converged) << "seed " << seeds[k] << ": t* " << on[k].convergence_frame;
    EXPECT_EQ(on[k].conflict_ratio, 0.0) << "seed " << seeds[k];
  }
}

// The observation carries the event gate's signals: a hand-set policy "transmit iff
// changed_since_send or refresh_progress = 1" (features 8 and 9) makes, greedily, exactly the event
// gate's choices, frame for frame.
// A greedy policy gate of one hidden unit: positive iff 10 x (the sum of the features named by
// index) > `threshold`, the output saturating the sigmoid either way. Parameters: W0 (1 x 12),
// b0, W1 (1 x 1), b1.
agent::GateOptions hand_set_gate(std::initializer_list<int> features, double threshold) {
  auto policy = agent::GatePolicy::initial({agent::kObservationSize, 1, 1}, 1);
  Eigen::VectorXd p = Eigen::VectorXd::Zero(policy.actor().parameters().size());
  for (int f : features) p(f) = 10.0;
  p(agent::kObservationSize) = -threshold;
  p(agent::kObservationSize + 1) = 100.0;
  EXPECT_TRUE(policy.mutable_actor().set_parameters(p).ok());
  agent::GateOptions gate;
  gate.kind = agent::GateKind::kPolicy;
  gate.policy = std::make_shared<const agent::GatePolicy>(policy);
  gate.greedy = true;
  return gate;
}

TEST(InProcess, APolicyOnTheSendFeaturesReproducesTheEventGate) {
  const auto s = sar();
  // 10 changed + 10 refresh_progress > 9.5.
  const agent::GateOptions learned = hand_set_gate({8, 9}, 9.5);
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

// The news gate through the nodes: a policy that reads only changed_since_send (transmit iff it
// is set) is it, episode for episode, the safety floor included; beside the event gate it sends
// less once the allocation has settled (the floor's refresh comes every 30 rounds, not 10).
TEST(InProcess, ThePolicyOfChangedSinceSendAloneIsTheNewsGate) {
  const auto s = sar();
  const agent::GateOptions learned = hand_set_gate({8}, 5.0);  // 10 changed > 5
  auto news = agent::parse_gate("news");
  ASSERT_TRUE(news.ok()) << news.error().message;
  agent::GateOptions event;
  event.kind = agent::GateKind::kEvent;
  for (uint64_t seed : {5, 6}) {
    const auto a = run_gated_episode(s, seed, learned), b = run_gated_episode(s, seed, *news),
               c = run_gated_episode(s, seed, event);
    EXPECT_EQ(a.reward, b.reward) << "seed " << seed;
    EXPECT_EQ(a.bytes_per_frame, b.bytes_per_frame) << "seed " << seed;
    EXPECT_EQ(a.convergence_frame, b.convergence_frame) << "seed " << seed;
    ASSERT_TRUE(b.converged && c.converged) << "seed " << seed;
    EXPECT_GT(b.bytes_after_convergence, 0) << "seed " << seed;  // the floor's refreshes
    EXPECT_LT(b.bytes_after_convergence, c.bytes_after_convergence) << "seed " << seed;
  }
}

}  // namespace
}  // namespace tacc::trainer
