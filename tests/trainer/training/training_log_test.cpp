#include "trainer/training/training_log.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace tacc::trainer {
namespace {

IterationRecord record() {
  IterationRecord r;
  r.iteration = 3;
  r.episodes = 4;
  r.samples = 812;
  r.episode_reward = -1.25;
  r.conflict_ratio = 0.125;
  r.bytes_per_frame = 1234.567;
  r.convergence_frame = 18.25;
  r.converged_share = 0.75;
  r.lambda = 0.5;
  r.mean_cost_kb = 0.0425;
  r.approx_kl = 0.001;
  r.entropy = 0.69;
  r.transmit_share = 0.4321;
  r.wall_s = 12.3456;
  r.decisions_per_s = 98765.4;
  r.losses = {1, 2, 3};
  return r;
}

TEST(TrainingLog, TheRowHasTheHeadersColumnsInItsFormats) {
  const std::string row = training_csv_row(record());
  EXPECT_EQ(row,
            "3,4,812,-1.250000,0.125000,1234.57,18.25,0.750,0.500000,0.042500,0.001000,0.690000,"
            "0.4321,12.35,98765,1,2,3\n");
  const std::string header = kTrainingCsvHeader;
  EXPECT_EQ(std::count(row.begin(), row.end(), ','), std::count(header.begin(), header.end(), ','));
}

TEST(TrainingLog, TheProgressLineCarriesTheSourcesNote) {
  EXPECT_EQ(progress_line(record(), 10, 42.4, "  experience gaps 1 missing 2"),
            "iter 3/10  samples 812  reward -1.250  conflicts 0.125  bytes/frame 1235  t* 18  "
            "lambda 0.500  transmit 0.43  98765 decisions/s  experience gaps 1 missing 2  42 s "
            "left");
}

}  // namespace
}  // namespace tacc::trainer
