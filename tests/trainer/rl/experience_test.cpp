// The paper's Fig. 1 example: three agents deciding asynchronously over frames 1-4.
//   agent 0 decides at frames 1, 2 and 4; agent 1 at 1 and 3; agent 2 at 1 and 4.
//   The shared reward of the transition into frame f is reward[f]: 10, 20, 30 for f = 2, 3, 4.
#include "trainer/rl/experience.hpp"

#include <gtest/gtest.h>

namespace tacc::trainer {
namespace {

std::vector<Decision> fig1() {
  std::vector<Decision> d;
  for (auto [agent, frame] : {std::pair{0, 1}, {0, 2}, {0, 4}, {1, 1}, {1, 3}, {2, 1}, {2, 4}}) {
    Decision x;
    x.agent = agent;
    x.frame = frame;
    x.action = true;
    x.cost = 100 * agent + frame;
    d.push_back(x);
  }
  return d;
}

const std::vector<double> kReward{0, 0, 10, 20, 30};  // index = frame

std::vector<std::vector<double>> rewards(const std::vector<std::vector<Step>>& t) {
  std::vector<std::vector<double>> out;
  for (const auto& steps : t) {
    out.emplace_back();
    for (const Step& s : steps) out.back().push_back(s.reward);
  }
  return out;
}

TEST(Experience, SplicingAccruesTheRewardsBetweenAnAgentsDecisions) {
  const auto t = aggregate(fig1(), kReward, 3, Aggregation::kSplice);
  // Agent 0: frame 1 -> transition into 2 (10); frame 2 -> into 3 and 4 (20 + 30); frame 4: none.
  // Agent 1: frame 1 -> into 2, 3 (10 + 20); frame 3 -> into 4 (30).
  // Agent 2: frame 1 -> into 2, 3, 4 (60); frame 4: none.
  EXPECT_EQ(rewards(t), (std::vector<std::vector<double>>{{10, 50, 0}, {30, 30}, {60, 0}}));
  ASSERT_EQ(t[1].size(), 2u);
  EXPECT_EQ(t[1][1].decision.frame, 3);
  EXPECT_EQ(t[1][1].decision.cost, 103);
  EXPECT_TRUE(t[1][1].last);
  EXPECT_FALSE(t[1][0].last);
  for (const auto& steps : t)
    for (const Step& s : steps) EXPECT_FALSE(s.padded);
}

TEST(Experience, PaddingFillsTheSynchronousGrid) {
  const auto t = aggregate(fig1(), kReward, 3, Aggregation::kPad);
  // Grid frames 1, 2, 3, 4; each step gets the reward of the transition to the next grid frame.
  for (const auto& steps : t) ASSERT_EQ(steps.size(), 4u);
  EXPECT_EQ(rewards(t),
            (std::vector<std::vector<double>>{{10, 20, 30, 0}, {10, 20, 30, 0}, {10, 20, 30, 0}}));
  // Agent 0 did not decide at 3, agent 1 not at 2 or 4, agent 2 not at 2 or 3.
  auto pads = [&](int a) {
    std::vector<int> f;
    for (const Step& s : t[a])
      if (s.padded) f.push_back(s.decision.frame);
    return f;
  };
  EXPECT_EQ(pads(0), (std::vector<int>{3}));
  EXPECT_EQ(pads(1), (std::vector<int>{2, 4}));
  EXPECT_EQ(pads(2), (std::vector<int>{2, 3}));
  EXPECT_FALSE(t[2][3].padded);
  EXPECT_EQ(t[2][3].decision.cost, 204);
}

TEST(Experience, DiscardingKeepsOnlyTheRewardRightAfterEachDecision) {
  const auto t = aggregate(fig1(), kReward, 3, Aggregation::kDiscard);
  EXPECT_EQ(rewards(t), (std::vector<std::vector<double>>{{10, 20, 0}, {10, 30}, {10, 0}}));
}

TEST(Experience, SplicingLosesNoRewardAndDiscardingDoes) {
  // Every agent sums, over its own trajectory, every reward after its first decision.
  const auto s = aggregate(fig1(), kReward, 3, Aggregation::kSplice);
  for (const auto& steps : s) {
    double total = 0;
    for (const Step& x : steps) total += x.reward;
    EXPECT_EQ(total, 60);
  }
  auto a = parse_aggregation("pad");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(*a, Aggregation::kPad);
  auto bad = parse_aggregation("splicing");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, Code::kInvalidArgument);
  EXPECT_EQ(bad.error().message, "must be splice, pad or discard, got 'splicing'");
}

}  // namespace
}  // namespace tacc::trainer
