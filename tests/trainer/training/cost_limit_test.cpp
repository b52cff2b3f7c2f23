#include "trainer/training/cost_limit.hpp"

#include <gtest/gtest.h>

namespace tacc::trainer {
namespace {

agent::Scenario frame(int agents, int slots, int compute_min, int compute_max, int mtu_bits) {
  agent::Scenario s;
  s.agents.resize(agents);
  s.channel.slots_per_frame = slots;
  s.channel.mtu_bits = mtu_bits;
  s.nodes.compute_frames_min = compute_min;
  s.nodes.compute_frames_max = compute_max;
  return s;
}

TEST(CostLimit, AFrameThatCarriesEveryMessageAllowsTheMeanMessage) {
  // 10 agents, a round every 2 frames, 250 B = 2000 bits = 2 slots of 1000 bits: the swarm asks
  // for 10 * 0.5 * 2 = 10 slots of the 64: p_sup = 6.4, clamped to 1.
  const CostLimit c = supportable_cost_limit(frame(10, 64, 1, 3, 1000), 250);
  EXPECT_DOUBLE_EQ(c.kb_per_decision, 0.25);
  EXPECT_EQ(c.derivation,
            "c_sup = p_sup * E[message] = 1.000 * 250 B = 250.0 B per decision (p_sup = 64 slots "
            "/ (10 agents * 0.50 rounds/frame * 2 slots/message))");
}

TEST(CostLimit, AScarceFrameScalesTheMessageByTheShareItCarries) {
  // 30 agents, a round every 3 frames, 300 B = 2400 bits = 3 slots: 30 * (1/3) * 3 = 30 slots
  // asked for, 16 available: p_sup = 16/30, c_sup = 16/30 * 300 B = 160 B.
  const CostLimit c = supportable_cost_limit(frame(30, 16, 2, 4, 1000), 300);
  EXPECT_NEAR(c.kb_per_decision, 0.160, 1e-12);
  EXPECT_EQ(c.derivation,
            "c_sup = p_sup * E[message] = 0.533 * 300 B = 160.0 B per decision (p_sup = 16 slots "
            "/ (30 agents * 0.33 rounds/frame * 3 slots/message))");
}

TEST(CostLimit, NoMessageTakesOneSlotAndAllowsNothing) {
  const CostLimit c = supportable_cost_limit(frame(4, 2, 1, 1, 1000), 0);
  EXPECT_EQ(c.kb_per_decision, 0.0);
  EXPECT_NE(c.derivation.find("0.500 * 0 B = 0.0 B per decision"), std::string::npos)
      << c.derivation;
  EXPECT_NE(c.derivation.find("1 slots/message"), std::string::npos) << c.derivation;
}

TEST(CostLimit, MeanMessageBytesCountsOnlyTheDecisionsThatTransmitted) {
  EpisodeOutcome e;
  EXPECT_EQ(mean_message_bytes(e), 0.0);
  for (double bytes : {100.0, 0.0, 300.0}) {
    Decision d;
    d.action = bytes > 0;
    d.cost = bytes;
    e.decisions.push_back(d);
  }
  EXPECT_DOUBLE_EQ(mean_message_bytes(e), 200.0);
}

// --cost-before-tstar: the decisions before t* (frames 1 to t* - 1) cost `weight` x their bytes,
// the others their bytes; an unconverged episode's all count as before.
TEST(CostLimit, TheCostBeforeConvergenceIsWeighed) {
  EpisodeOutcome e;
  e.converged = true;
  e.convergence_frame = 10;
  for (int frame : {3, 9, 10, 40}) {
    Decision d;
    d.frame = frame;
    d.action = true;
    d.cost = 100;
    e.decisions.push_back(d);
  }
  EpisodeOutcome same = e;
  weigh_cost_before_convergence(same, 1.0);
  for (const Decision& d : same.decisions) EXPECT_EQ(d.cost, 100);
  weigh_cost_before_convergence(e, 0.25);
  std::vector<double> costs;
  for (const Decision& d : e.decisions) costs.push_back(d.cost);
  EXPECT_EQ(costs, (std::vector<double>{25, 25, 100, 100}));
  EpisodeOutcome stuck = same;
  stuck.converged = false;
  stuck.convergence_frame = 136;  // the episode's length
  weigh_cost_before_convergence(stuck, 0.0);
  for (const Decision& d : stuck.decisions) EXPECT_EQ(d.cost, 0.0);
}

TEST(CostLimit, AGivenLimitSaysWhereItCameFrom) {
  const CostLimit c = given_cost_limit(0.04, "--cost-limit-bytes");
  EXPECT_EQ(c.kb_per_decision, 0.04);
  EXPECT_EQ(c.derivation, "c_sup = 40.0 B per decision (--cost-limit-bytes)");
}

TEST(CostLimit, DerivedFromAWarmUpEpisodeOfTheScenario) {
  auto file = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) +
                                        "/launch/scenarios/sar_10uav_20tasks.json");
  ASSERT_TRUE(file.ok());
  auto s = agent::resolve_scenario(*file, 1);
  ASSERT_TRUE(s.ok());
  const auto policy = agent::GatePolicy::initial({agent::kObservationSize, 8, 1}, 1);
  const CostLimit c = derive_cost_limit(*file, *s, 1, policy);
  const auto warm = run_episode(*file, 1 + 999'999, policy, false);
  const CostLimit expected = supportable_cost_limit(*s, mean_message_bytes(warm));
  EXPECT_GT(c.kb_per_decision, 0.0);
  EXPECT_EQ(c.kb_per_decision, expected.kb_per_decision);
  EXPECT_EQ(c.derivation, expected.derivation);
}

}  // namespace
}  // namespace tacc::trainer
