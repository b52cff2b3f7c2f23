#include "channel_emulator/metrics/allocation_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tacc::channel {
namespace {

agent::Scenario three_tasks() {
  agent::Scenario s;
  s.side_m = 10000;
  s.discount = 1.0;
  s.agents.push_back({0, {0, 0}, 10.0, 3});
  s.agents.push_back({1, {3000, 0}, 10.0, 3});
  for (int k = 0; k < 3; ++k) {
    agent::TaskSpec t;
    t.id = k;
    t.position = {1000.0 * (k + 1), 0};
    s.tasks.push_back(t);
  }
  s.tasks[2].deadline_s = 50;  // agent 0 reaches it at 300 s, agent 1 at 0 s
  return s;
}

agent::Bundle bundle(std::vector<int> path) {
  agent::Bundle b;
  b.tasks = path;
  b.path = path;
  b.bids.assign(path.size(), 0.1f);
  return b;
}

TEST(AllocationMetrics, ConflictsUnassignedLateAndRewardCreditedOnce) {
  const auto s = three_tasks();
  // Both hold task 1; nobody holds task 0; agent 0 reaches task 2 late.
  const auto q = evaluate_allocation(s, {bundle({1, 2}), bundle({1})});
  EXPECT_EQ(q.conflicted_tasks, 1);
  EXPECT_NEAR(q.conflict_ratio, 1.0 / 3.0, 1e-12);
  EXPECT_EQ(q.unassigned_tasks, 1);
  EXPECT_EQ(q.late_tasks, 1);
  // Task 1 credited once, to the better claimant (agent 1, 1 km away: e^-1, not agent 0's e^-2);
  // the late task 2 scores nothing.
  EXPECT_NEAR(q.total_reward, std::exp(-1.0), 1e-12);
  EXPECT_EQ(count_conflicted_tasks(3, {bundle({0, 1}), bundle({1, 0}), bundle({2})}), 2);
}

TEST(ConvergenceTracker, ConvergenceIsTheStepAfterTheLastConflict) {
  ConvergenceTracker t(10);
  t.record(1, 0, 100);
  t.record(2, 3, 100);
  t.record(3, 1, 50);
  t.record(4, 0, 0);
  t.record(5, 0, 0);
  EXPECT_TRUE(t.converged());
  EXPECT_EQ(t.convergence_step(), 4);
  EXPECT_EQ(t.max_conflicted(), 3);
  EXPECT_EQ(t.total_bytes(), 250);
  EXPECT_DOUBLE_EQ(t.overhead_bytes_per_step(), 50.0);
}

// The bytes split at t*: steps 1 to t* - 1 (up to the last conflict) and t* on; censored, all
// of them come before.
TEST(ConvergenceTracker, TheBytesSplitAtTheConvergenceStep) {
  ConvergenceTracker t(10);
  t.record(1, 0, 100);
  t.record(2, 3, 100);
  EXPECT_EQ(t.bytes_before_convergence(), 200);
  t.record(3, 1, 50);
  t.record(4, 0, 7);
  t.record(5, 0, 3);
  ASSERT_EQ(t.convergence_step(), 4);
  EXPECT_EQ(t.bytes_before_convergence(), 250);
  EXPECT_EQ(t.bytes_after_convergence(), 10);
  EXPECT_EQ(t.bytes_before_convergence() + t.bytes_after_convergence(), t.total_bytes());
  t.record(6, 2, 40);  // a late conflict moves t* and the split
  EXPECT_EQ(t.bytes_before_convergence(), 300);
  EXPECT_EQ(t.bytes_after_convergence(), 0);
  ConvergenceTracker calm(4);  // never a conflict: t* = 1, every byte after it
  calm.record(1, 0, 5);
  calm.record(2, 0, 5);
  EXPECT_EQ(calm.convergence_step(), 1);
  EXPECT_EQ(calm.bytes_before_convergence(), 0);
  EXPECT_EQ(calm.bytes_after_convergence(), 10);
}

// eq. 20 over the episode: a run stopped after step 3 of 8 that repeats its last step (30
// bytes) gives the overhead of the 8 steps, (100 + 50 + 30 + 5 x 30) / 8.
TEST(ConvergenceTracker, RepeatingTheLastStepCountsTheSkippedStepsInEq20) {
  EXPECT_DOUBLE_EQ(overhead_bytes_per_step(330, 8), 41.25);
  EXPECT_DOUBLE_EQ(overhead_bytes_per_step(330, 0), 0.0);
  ConvergenceTracker t(8);
  t.record(1, 2, 100);
  t.record(2, 0, 50);
  t.record(3, 0, 30);
  t.repeat_last_step(8, 30);
  EXPECT_EQ(t.steps(), 8);
  EXPECT_EQ(t.total_bytes(), 330);
  EXPECT_DOUBLE_EQ(t.overhead_bytes_per_step(), 41.25);
  EXPECT_EQ(t.convergence_step(), 2);
  EXPECT_TRUE(t.converged());
  ConvergenceTracker stuck(5);  // a conflict that nothing will resolve stays to the end
  stuck.record(1, 1, 0);
  stuck.repeat_last_step(5, 0);
  EXPECT_TRUE(stuck.censored());
  EXPECT_EQ(stuck.convergence_step(), 5);
}

TEST(ConvergenceTracker, ConflictAtTheEndIsCensoredAtTheEpisodeLength) {
  ConvergenceTracker t(6);
  t.record(1, 0, 0);
  t.record(2, 2, 0);
  EXPECT_FALSE(t.converged());
  EXPECT_TRUE(t.censored());
  EXPECT_EQ(t.convergence_step(), 6);
}

TEST(ConvergenceTracker, NoConflictEverConvergesAtStepOne) {
  ConvergenceTracker t(6);
  t.record(1, 0, 0);
  t.record(2, 0, 0);
  EXPECT_EQ(t.convergence_step(), 1);
}

}  // namespace
}  // namespace tacc::channel
