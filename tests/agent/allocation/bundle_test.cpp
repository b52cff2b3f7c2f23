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
  EXPECT_GE(b.bids[0], b.bids[1]);  // warped: bids along a bundle never increase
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

// The three tasks of Scoring.PathReadingDoesNotHaveDiminishingMarginalGain: a at (2000,0), k at
// (1000,1000), c at (1000,900). The agent first can win only a; then c, then k are freed, and
// each would gain more than a's bid (c in front of a, k between c and a).
TEST(Bundle, PathReadingWarpsBidsSoTheyNeverIncreaseAlongTheBundle) {
  for (auto reading : {DistanceReading::kPath, DistanceReading::kStart}) {
    Scenario s;
    s.side_m = 3000;
    s.discount = 1.0;
    s.distance_reading = reading;
    s.agents.push_back({0, {0, 0}, 10.0, 3});
    s.agents.push_back({1, {3000, 3000}, 10.0, 3});
    for (Vec2 p : {Vec2{2000, 0}, Vec2{1000, 1000}, Vec2{1000, 900}}) {
      TaskSpec t;
      t.id = static_cast<int>(s.tasks.size());
      t.position = p;
      s.tasks.push_back(t);
    }
    const Scorer sc(s, 0);
    Bundle b;
    std::vector<TaskBelief> beliefs(3);
    beliefs[1] = beliefs[2] = {1, 10.0f, 1};  // held by agent 1, out of reach
    build_bundle(sc, b, beliefs, [](int) {});
    ASSERT_EQ(b.tasks, (std::vector<int>{0}));
    const Bid first = b.bids[0];
    EXPECT_EQ(first, quantize_bid(sc.best_insertion(std::vector<int>{}, 0).gain));
    beliefs[2] = {};  // c freed
    build_bundle(sc, b, beliefs, [](int) {});
    ASSERT_EQ(b.tasks, (std::vector<int>{0, 2})) << to_string(reading);
    const Bid c_gain = quantize_bid(sc.best_insertion(std::vector<int>{0}, 2).gain);
    if (reading == DistanceReading::kPath) {
      EXPECT_GT(c_gain, first);     // c in front of a gains more than a's bid...
      EXPECT_EQ(b.bids[1], first);  // ...and is announced at a's bid
      EXPECT_EQ(beliefs[2].bid, first);
      beliefs[1] = {};  // k freed: between c and a it gains more still, and is capped too
      build_bundle(sc, b, beliefs, [](int) {});
      ASSERT_EQ(b.tasks, (std::vector<int>{0, 2, 1}));
      EXPECT_EQ(b.path, (std::vector<int>{2, 1, 0}));
      EXPECT_EQ(b.bids[2], first);
    } else {
      EXPECT_EQ(b.bids[1], c_gain);  // the start reading announces the plain gain
    }
  }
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
