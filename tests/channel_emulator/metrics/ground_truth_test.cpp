#include "channel_emulator/metrics/ground_truth.hpp"

#include <gtest/gtest.h>

namespace tacc::channel {
namespace {

TEST(GroundTruth, SharedRewardIsTheDecreaseOfSummedConflicts) {
  GroundTruth g(3, 4);
  // Agents 0 and 1 both hold task 2; all three hold task 3.
  auto a = g.update({{2, 3}, {2, 3}, {3}});
  EXPECT_EQ(a.conflicted_tasks, 2);
  EXPECT_DOUBLE_EQ(a.conflict_ratio, 0.5);
  // Delta p_0 = (|{2,3} cap {2,3}| + |{2,3} cap {3}|) / 3 = 3/3; Delta p_1 = 3/3; Delta p_2 = 2/3.
  EXPECT_DOUBLE_EQ(a.summed_conflicts, 8.0 / 3.0);
  EXPECT_DOUBLE_EQ(a.reward, -8.0 / 3.0);
  auto b = g.update({{2}, {3}, {}});
  EXPECT_EQ(b.conflicted_tasks, 0);
  EXPECT_DOUBLE_EQ(b.reward, 8.0 / 3.0);
  auto c = g.update({{2}, {3}, {}});
  EXPECT_DOUBLE_EQ(c.reward, 0.0);
}

}  // namespace
}  // namespace tacc::channel
