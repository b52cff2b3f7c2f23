#include "agent/allocation/scoring.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "agent/common/random.hpp"
#include "agent/scenario/scenario_generator.hpp"
#include "tests/agent/allocation/flight_oracle.hpp"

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

using testing::fly;

TEST(Scoring, PathReadingScoresTheFlownTour) {
  const Scenario s = line_scenario();
  ASSERT_EQ(s.distance_reading, DistanceReading::kPath);  // the default
  const Scorer scorer(s, 0);
  // Path [1, 0]: task 1 at 2 km is reached at 200 s; then back 1 km to task 0: flown 3 km, at
  // 200 + 10 (service) + 100 = 310 s.
  const std::vector<int> path{1, 0};
  const double expected =
      std::pow(0.99, 200.0) * std::exp(-2.0) + std::pow(0.99, 310.0) * std::exp(-3.0);
  EXPECT_NEAR(scorer.path_score(path), expected, 1e-12);
  EXPECT_DOUBLE_EQ(scorer.arrival_time_s(path, 0), 200.0);
  EXPECT_DOUBLE_EQ(scorer.arrival_time_s(path, 1), 310.0);
  EXPECT_DOUBLE_EQ(scorer.tour_length_m(path), 3000.0);
  EXPECT_NEAR(fly(s, 0, path).reward, scorer.path_score(path), 1e-15);
}

TEST(Scoring, StartReadingScoresTheStraightLineFromTheStart) {
  Scenario s = line_scenario();
  s.distance_reading = DistanceReading::kStart;
  const Scorer scorer(s, 0);
  // Path [1, 0]: task 1 at 2 km is reached at tau = 200 s; task 0 at 1 km at 100 + 10 s.
  const std::vector<int> path{1, 0};
  const double expected =
      std::pow(0.99, 200.0) * std::exp(-2.0) + std::pow(0.99, 110.0) * std::exp(-1.0);
  EXPECT_NEAR(scorer.path_score(path), expected, 1e-12);
  EXPECT_DOUBLE_EQ(scorer.arrival_time_s(path, 0), 200.0);
  EXPECT_DOUBLE_EQ(scorer.arrival_time_s(path, 1), 110.0);
  EXPECT_FALSE(scorer.warps_bids());
}

TEST(Scoring, BestInsertionPutsTheRicherTaskFirst) {
  for (auto reading : {DistanceReading::kPath, DistanceReading::kStart}) {
    Scenario s = line_scenario();
    s.distance_reading = reading;
    const Scorer scorer(s, 0);
    const std::vector<int> path{1};
    const auto ins = scorer.best_insertion(path, 0);  // task 0 is closer: worth more, goes first
    ASSERT_TRUE(ins.feasible()) << to_string(reading);
    EXPECT_EQ(ins.position, 0) << to_string(reading);
    const std::vector<int> with{0, 1};
    EXPECT_NEAR(ins.gain, scorer.path_score(with) - scorer.path_score(path), 1e-12);
  }
}

TEST(Scoring, LateTaskScoresNothingAndInsertionNeverMakesATaskLate) {
  for (auto reading : {DistanceReading::kPath, DistanceReading::kStart}) {
    Scenario s = line_scenario();
    s.distance_reading = reading;
    s.tasks[2].deadline_s = 305.0;  // reached at 300 s if first, 310 s if after task 0
    const Scorer scorer(s, 0);
    const std::vector<int> late{0, 2};
    EXPECT_NEAR(scorer.path_score(late), std::pow(0.99, 100.0) * std::exp(-1.0), 1e-12);
    // Inserting task 0 before task 2 would make task 2 late: only the position after it is valid.
    const std::vector<int> path{2};
    const auto ins = scorer.best_insertion(path, 0);
    ASSERT_TRUE(ins.feasible()) << to_string(reading);
    EXPECT_EQ(ins.position, 1) << to_string(reading);
    // A task whose own deadline cannot be met has no position at all.
    s.tasks[1].deadline_s = 150.0;  // 2 km at 10 m/s = 200 s
    const Scorer tight(s, 0);
    EXPECT_FALSE(tight.best_insertion(std::vector<int>{}, 1).feasible()) << to_string(reading);
  }
}

// The example: one UAV at 10 m/s, service 10 s, tasks at (1000,0) with deadline 105 s
// and (0,500) with deadline 70 s. Read from the start, [0, 1] is planned with arrivals 100 s and
// 60 s and nothing late, but flown task 1 is reached at 221.8 s. Read along the path, the two
// cannot both be served in time, and no insertion pretends they can.
TEST(Scoring, PathReadingNeverPlansWhatCannotBeFlownInTime) {
  Scenario s;
  s.side_m = 2000;
  s.discount = 0.99;
  s.agents.push_back({0, {0, 0}, 10.0, 2});
  TaskSpec far, near;
  far.id = 0;
  far.position = {1000, 0};
  far.service_time_s = 10;
  far.deadline_s = 105;
  near.id = 1;
  near.position = {0, 500};
  near.service_time_s = 10;
  near.deadline_s = 70;
  s.tasks = {far, near};

  s.distance_reading = DistanceReading::kStart;
  const Scorer start(s, 0);
  const auto old = start.best_insertion(std::vector<int>{0}, 1);
  ASSERT_TRUE(old.feasible());
  EXPECT_EQ(old.position, 1);  // the plan [0, 1] of the issue
  EXPECT_DOUBLE_EQ(start.arrival_time_s(std::vector<int>{0, 1}, 1), 60.0);
  EXPECT_NEAR(fly(s, 0, {0, 1}).arrival_s[1], 221.8, 0.05);  // flown: late

  s.distance_reading = DistanceReading::kPath;
  const Scorer path(s, 0);
  EXPECT_FALSE(path.best_insertion(std::vector<int>{0}, 1).feasible());
  EXPECT_FALSE(path.best_insertion(std::vector<int>{1}, 0).feasible());
}

// Ties between positions (path reading): equal gains go to the shorter flown tour, then the
// later position. With distance_scale_m huge and phi = 1 every position of a task gains its
// base reward exactly.
TEST(Scoring, EqualGainsGoToTheShorterTourThenTheLaterPosition) {
  Scenario s;
  s.side_m = 2000;
  s.discount = 1.0;
  s.agents.push_back({0, {0, 0}, 10.0, 3});
  for (double x : {1000.0, 100.0, 1000.0}) {  // task 2 is where task 0 is
    TaskSpec t;
    t.id = static_cast<int>(s.tasks.size());
    t.position = {x, 0};
    t.distance_scale_m = 1e300;
    s.tasks.push_back(t);
  }
  const Scorer sc(s, 0);
  // Into [0]: before task 0 the tour is 1000 m, after it 1900 m: the same gain, the shorter tour.
  const auto near = sc.best_insertion(std::vector<int>{0}, 1);
  EXPECT_EQ(near.position, 0);
  EXPECT_DOUBLE_EQ(near.gain, 1.0);
  // Into [1, 0]: task 2 where task 0 is: positions 1 and 2 give the same 1000 m tour: the later.
  const auto same = sc.best_insertion(std::vector<int>{1, 0}, 2);
  EXPECT_EQ(same.position, 2);
}

// The other example: no service time, tasks at 100 m and 1000 m. Read from the start,
// every position gains the same and the earliest wins, giving [far, near]; along the path the
// far task goes after the near one.
TEST(Scoring, PathReadingFliesTheNearTaskFirst) {
  Scenario s;
  s.side_m = 2000;
  s.discount = 0.995;
  s.agents.push_back({0, {0, 0}, 10.0, 2});
  for (double x : {100.0, 1000.0}) {
    TaskSpec t;
    t.id = static_cast<int>(s.tasks.size());
    t.position = {x, 0};
    s.tasks.push_back(t);
  }
  for (auto reading : {DistanceReading::kPath, DistanceReading::kStart}) {
    s.distance_reading = reading;
    const Scorer sc(s, 0);
    const auto ins = sc.best_insertion(std::vector<int>{0}, 1);
    EXPECT_EQ(ins.position, reading == DistanceReading::kPath ? 1 : 0) << to_string(reading);
  }
}

// Why the path reading needs bid warping: a task already in the path can make another cheaper
// to fit in (scoring.hpp). phi = 1, no service time, one UAV at the origin.
TEST(Scoring, PathReadingDoesNotHaveDiminishingMarginalGain) {
  Scenario s;
  s.side_m = 3000;
  s.discount = 1.0;
  s.agents.push_back({0, {0, 0}, 10.0, 3});
  for (Vec2 p : {Vec2{2000, 0}, Vec2{1000, 1000}, Vec2{1000, 900}}) {  // a, k, c
    TaskSpec t;
    t.id = static_cast<int>(s.tasks.size());
    t.position = p;
    s.tasks.push_back(t);
  }
  const Scorer sc(s, 0);
  const auto k_after_a = sc.best_insertion(std::vector<int>{0}, 1);
  const auto c = sc.best_insertion(std::vector<int>{0}, 2);
  ASSERT_TRUE(c.feasible());
  ASSERT_GT(c.gain, 0.0);
  std::vector<int> with_c{0};
  with_c.insert(with_c.begin() + c.position, 2);
  EXPECT_EQ(with_c, (std::vector<int>{2, 0}));
  const auto k_after_c = sc.best_insertion(with_c, 1);
  EXPECT_NEAR(k_after_a.gain, 0.167, 0.001);
  EXPECT_NEAR(k_after_c.gain, 0.225, 0.001);
  EXPECT_GT(k_after_c.gain, k_after_a.gain);
}

double clamped_gain(const Scorer& sc, const std::vector<int>& path, int task) {
  const auto ins = sc.best_insertion(path, task);
  return ins.feasible() ? std::max(0.0, ins.gain) : 0.0;
}

// DMG of the start reading: for random scenarios (half of the tasks with deadlines), random
// bundles built by best-position insertion, every task k and every other task c that the agent
// would add (gain > 0): gain(k | p) >= gain(k | p (+) c). The tolerance covers rounding in sums of
// ~10 terms.
TEST(Scoring, StartReadingHasDiminishingMarginalGainOnRandomScenarios) {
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
    r->distance_reading = DistanceReading::kStart;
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
