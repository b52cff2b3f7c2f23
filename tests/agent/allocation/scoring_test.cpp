#include "agent/allocation/scoring.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "agent/common/random.hpp"
#include "agent/scenario/scenario_generator.hpp"

namespace tacc::agent {
namespace {

// One agent at the origin, speed 10 m/s; tasks on the x axis; phi = 0.99 per second.
Scenario line_scenario() {
  Scenario s;
  s.side_m = 10000;
  s.discount = 0.99;
  s.agents.push_back({0, {0, 0}, 10.0, 3});
  for (int k = 0; k < 3; ++k) {
    TaskSpec t;
    t.id = k;
    t.position = {1000.0 * (k + 1), 0};
    t.service_time_s = 10.0;
    s.tasks.push_back(t);
  }
  return s;
}

TEST(Scoring, PathScoreFollowsEquations22To24) {
  const Scenario s = line_scenario();
  const Scorer scorer(s, 0);
  // Path [1, 0]: task 1 at 2 km is reached at tau = 200 s; task 0 at 1 km at 100 + 10 s.
  const std::vector<int> path{1, 0};
  const double expected =
      std::pow(0.99, 200.0) * std::exp(-2.0) + std::pow(0.99, 110.0) * std::exp(-1.0);
  EXPECT_NEAR(scorer.path_score(path), expected, 1e-12);
  EXPECT_DOUBLE_EQ(scorer.arrival_time_s(path, 0), 200.0);
  EXPECT_DOUBLE_EQ(scorer.arrival_time_s(path, 1), 110.0);
}

TEST(Scoring, BestInsertionPutsTheRicherTaskFirst) {
  const Scenario s = line_scenario();
  const Scorer scorer(s, 0);
  const std::vector<int> path{1};
  const auto ins = scorer.best_insertion(path, 0);  // task 0 is closer: worth more, goes first
  ASSERT_TRUE(ins.feasible());
  EXPECT_EQ(ins.position, 0);
  const std::vector<int> with{0, 1};
  EXPECT_NEAR(ins.gain, scorer.path_score(with) - scorer.path_score(path), 1e-12);
}

TEST(Scoring, LateTaskScoresNothingAndInsertionNeverMakesATaskLate) {
  Scenario s = line_scenario();
  s.tasks[2].deadline_s = 305.0;  // reached at 300 s if first, 310 s if after one task
  const Scorer scorer(s, 0);
  const std::vector<int> late{0, 2};
  EXPECT_NEAR(scorer.path_score(late), std::pow(0.99, 100.0) * std::exp(-1.0), 1e-12);
  // Inserting task 0 before task 2 would make task 2 late: only the position after it is valid.
  const std::vector<int> path{2};
  const auto ins = scorer.best_insertion(path, 0);
  ASSERT_TRUE(ins.feasible());
  EXPECT_EQ(ins.position, 1);
  // A task whose own deadline cannot be met has no position at all.
  s.tasks[1].deadline_s = 150.0;  // 2 km at 10 m/s = 200 s
  const Scorer tight(s, 0);
  EXPECT_FALSE(tight.best_insertion(std::vector<int>{}, 1).feasible());
}

double clamped_gain(const Scorer& sc, const std::vector<int>& path, int task) {
  const auto ins = sc.best_insertion(path, task);
  return ins.feasible() ? std::max(0.0, ins.gain) : 0.0;
}

// DMG: for random scenarios (half of the tasks with deadlines), random bundles built by
// best-position insertion, every task k and every other task c that the agent would add (gain
// > 0): gain(k | p) >= gain(k | p (+) c). The tolerance covers rounding in sums of ~10 terms.
TEST(Scoring, DiminishingMarginalGainOnRandomScenarios) {
  int checked = 0;
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    GeneratorOptions g;
    g.num_agents = 3;
    g.num_tasks = 12;
    g.seed = seed;
    g.capacity = 6;
    g.deadline_fraction = 0.5;
    g.discount = 0.99;
    auto r = resolve_scenario(generate_scenario(g), seed);
    ASSERT_TRUE(r.ok()) << r.error().message;
    Rng rng(seed);
    for (int a = 0; a < 3; ++a) {
      const Scorer sc(*r, a);
      std::vector<int> path;
      const int size = static_cast<int>(rng.below(5));
      for (int tries = 0; tries < 20 && static_cast<int>(path.size()) < size; ++tries) {
        const int t = static_cast<int>(rng.below(12));
        if (std::find(path.begin(), path.end(), t) != path.end()) continue;
        const auto ins = sc.best_insertion(path, t);
        if (ins.feasible() && ins.gain > 0) path.insert(path.begin() + ins.position, t);
      }
      for (int c = 0; c < 12; ++c) {
        if (std::find(path.begin(), path.end(), c) != path.end()) continue;
        const auto ic = sc.best_insertion(path, c);
        if (!ic.feasible() || ic.gain <= 0) continue;
        std::vector<int> bigger = path;
        bigger.insert(bigger.begin() + ic.position, c);
        for (int k = 0; k < 12; ++k) {
          if (k == c || std::find(path.begin(), path.end(), k) != path.end()) continue;
          ++checked;
          EXPECT_LE(clamped_gain(sc, bigger, k), clamped_gain(sc, path, k) + 1e-12)
              << "seed " << seed << " agent " << a << " task " << k << " after " << c;
        }
      }
    }
  }
  EXPECT_GT(checked, 10000);
}

TEST(Scoring, BidsAreQuantisedToFloat) {
  EXPECT_EQ(quantize_bid(0.1), 0.1f);
  EXPECT_EQ(quantize_bid(1.0 + 1e-12), 1.0f);
}

}  // namespace
}  // namespace tacc::agent
