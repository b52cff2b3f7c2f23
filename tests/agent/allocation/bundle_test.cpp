#include "agent/allocation/bundle.hpp"

#include <gtest/gtest.h>

namespace tacc::agent {
namespace {

Scenario two_agents_four_tasks() {
  Scenario s;
  s.side_m = 10000;
  s.discount = 0.99;
  s.agents.push_back({0, {0, 0}, 10.0, 2});
  s.agents.push_back({1, {4000, 0}, 10.0, 2});
  for (int k = 0; k < 4; ++k) {
    TaskSpec t;
    t.id = k;
    t.position = {500.0 + 1000.0 * k, 0};
    t.service_time_s = 5;
    s.tasks.push_back(t);
  }
  return s;
}

TEST(Bundle, GreedyGrowthToCapacityTakesTheLargestGainsFirst) {
  const Scenario s = two_agents_four_tasks();
  const Scorer sc(s, 0);
  Bundle b;
  std::vector<TaskBelief> beliefs(4);
  std::vector<int> bids;
  build_bundle(sc, b, beliefs, [&](int t) { bids.push_back(t); });
  ASSERT_EQ(b.tasks, (std::vector<int>{0, 1}));  // the two nearest tasks, nearest first
  EXPECT_EQ(b.path, (std::vector<int>{0, 1}));
  EXPECT_EQ(bids, (std::vector<int>{0, 1}));
  EXPECT_EQ(beliefs[0].winner, 0);
  EXPECT_GE(b.bids[0], b.bids[1]);  // DMG: bids along a bundle never increase
}

TEST(Bundle, SkipsTasksItCannotWinAndBreaksTiesByAgentId) {
  const Scenario s = two_agents_four_tasks();
  const Scorer sc(s, 1);
  Bundle b;
  std::vector<TaskBelief> beliefs(4);
  beliefs[3] = {0, 100.0f, 1};  // unbeatable bid by agent 0
  build_bundle(sc, b, beliefs, [](int) {});
  EXPECT_FALSE(b.contains(3));
  EXPECT_TRUE(b.contains(2));

  const Scorer sc0(s, 0);
  const Bid gain = quantize_bid(sc0.best_insertion(std::vector<int>{}, 0).gain);
  EXPECT_TRUE(can_win(gain, 0, {1, gain, 1}));   // equal bid, lower id wins
  EXPECT_FALSE(can_win(gain, 1, {0, gain, 1}));  // equal bid, higher id loses
  EXPECT_FALSE(can_win(0.0f, 0, {}));            // nothing is bid at zero gain
}

TEST(Bundle, ReleaseDropsTheFirstOutbidTaskAndResetsEverythingAfterIt) {
  Bundle b;
  b.tasks = {4, 2, 7, 1};
  b.path = {2, 4, 1, 7};
  b.bids = {0.9f, 0.8f, 0.7f, 0.6f};
  std::vector<TaskBelief> beliefs(8);
  for (int t : b.tasks) beliefs[t] = {0, 0.5f, 1};
  beliefs[2] = {3, 0.95f, 2};  // outbid on the second task
  std::vector<int> reset;
  EXPECT_EQ(release_outbid(0, b, beliefs, [&](int t) { reset.push_back(t); }), 3);
  EXPECT_EQ(b.tasks, (std::vector<int>{4}));
  EXPECT_EQ(b.path, (std::vector<int>{4}));
  EXPECT_EQ(reset, (std::vector<int>{7, 1}));
  EXPECT_EQ(beliefs[2].winner, 3);  // the outbid task keeps the new winner
  EXPECT_EQ(beliefs[7].winner, kNoAgent);
  EXPECT_EQ(beliefs[1].bid, 0.0f);
  EXPECT_EQ(release_outbid(0, b, beliefs, [](int) {}), 0);
}

}  // namespace
}  // namespace tacc::agent
