#include "trainer/eval/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tacc::trainer {
namespace {

TEST(Statistics, TQuantilesAreTheTablesForSmallDegreesOfFreedom) {
  EXPECT_EQ(t95(1), 12.706);
  EXPECT_EQ(t95(2), 4.303);
  EXPECT_EQ(t95(5), 2.571);
  EXPECT_EQ(t95(10), 2.228);
  EXPECT_EQ(t95(19), 2.093);
  EXPECT_EQ(t95(30), 2.042);
  EXPECT_EQ(t95(0), 0.0);
  EXPECT_EQ(t95(-3), 0.0);
}

TEST(Statistics, TQuantilesBeyondTheTableAreWithinAFewThousandthsOfTheExactOnes) {
  // t_{0.975}(df), exact to 4 decimals.
  const std::pair<int, double> exact[] = {
      {31, 2.0395}, {40, 2.0211}, {60, 2.0003}, {120, 1.9799}, {1000, 1.9623}};
  for (const auto& [df, t] : exact) EXPECT_NEAR(t95(df), t, 0.003) << df;
  EXPECT_DOUBLE_EQ(t95(50), 1.96 + 2.5 / 50);
}

TEST(Statistics, MeanVarianceAndConfidenceIntervalOfASmallSample) {
  const std::vector<double> x = {2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(mean(x), 5.0);
  EXPECT_DOUBLE_EQ(sample_variance(x, 5.0), 32.0 / 7);
  // t95(7) * s / sqrt(8) = 2.365 * sqrt(32 / 7 / 8)
  EXPECT_NEAR(ci95_half_width(x), 2.365 * std::sqrt(4.0 / 7), 1e-12);
  EXPECT_NEAR(ci95_half_width(x), 1.787772, 1e-6);
  EXPECT_NEAR(ci95_half_width({1, 2, 3}), 4.303 / std::sqrt(3.0), 1e-12);
}

TEST(Statistics, DegenerateSamplesHaveNoInterval) {
  EXPECT_EQ(mean({}), 0.0);
  EXPECT_EQ(ci95_half_width({}), 0.0);
  EXPECT_EQ(mean({3.5}), 3.5);
  EXPECT_EQ(ci95_half_width({3.5}), 0.0);
  EXPECT_EQ(sample_variance({3.5}, 3.5), 0.0);
  EXPECT_EQ(ci95_half_width({2, 2, 2}), 0.0);
}

TEST(Statistics, ChangeIsRelativeToTheBaselinesMagnitude) {
  EXPECT_DOUBLE_EQ(change_pct(90, 100), -10.0);
  EXPECT_DOUBLE_EQ(change_pct(5, -10), 150.0);
  EXPECT_DOUBLE_EQ(change_pct(-20, -10), -100.0);
  EXPECT_EQ(change_pct(5, 0), 0.0);
}

TEST(Statistics, AnEstimateComparesTheSameSeedsUnderTwoMethods) {
  const Estimate e = estimate({1, 2, 3}, {4, 4, 4});
  EXPECT_DOUBLE_EQ(e.mean, 2.0);
  EXPECT_NEAR(e.ci95, 4.303 / std::sqrt(3.0), 1e-12);
  EXPECT_DOUBLE_EQ(e.baseline_mean, 4.0);
  EXPECT_DOUBLE_EQ(e.change_pct, -50.0);
}

}  // namespace
}  // namespace tacc::trainer
