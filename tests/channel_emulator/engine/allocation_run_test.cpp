#include "channel_emulator/engine/allocation_run.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "agent/common/json_output.hpp"
#include "agent/scenario/scenario_generator.hpp"

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::channel {
namespace {

namespace fs = std::filesystem;

const std::string kSar = std::string(TACC_SOURCE_DIR) + "/launch/scenarios/sar_10uav_20tasks.json";

class AllocationRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tacc_allocation_run_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AllocationRunTest, WritesTheSummaryOfWhatItRan) {
  AllocationRunOptions o;
  o.scenario_path = kSar;
  o.out = dir_ / "lossy";
  o.seed = 4;
  o.medium = MediumKind::kLossy;
  o.loss = 0.3;
  auto s = AllocationRun(o).run();
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->algorithm(), "acbba");
  EXPECT_NE(s->medium().find("lossy"), std::string::npos) << s->medium();
  EXPECT_EQ(s->scenario(), "sar_10uav_20tasks");
  EXPECT_EQ(s->seed(), 4u);
  EXPECT_EQ(s->assignments_size(), 10);
  EXPECT_EQ(s->metrics().slots_per_frame(), 64);
  idl::RunSummary written;
  ASSERT_TRUE(read_json_file((o.out / "summary.json").string(), &written));
  EXPECT_EQ(written.SerializeAsString(), s->SerializeAsString());
  EXPECT_TRUE(fs::exists(o.out / "scenario.json"));

  // The same seeds, the same run; the medium's seed is its own.
  o.out = dir_ / "again";
  auto again = AllocationRun(o).run();
  ASSERT_TRUE(again);
  EXPECT_EQ(again->metrics().SerializeAsString(), s->metrics().SerializeAsString());
}

TEST_F(AllocationRunTest, SgaRunsWithoutAMedium) {
  AllocationRunOptions o;
  o.scenario_path = kSar;
  o.out = dir_ / "sga";
  o.run.algorithm = AllocationAlgorithm::kSga;
  auto s = AllocationRun(o).run();
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->algorithm(), "sga");
  EXPECT_EQ(s->medium(), "none (centralised)");
  EXPECT_EQ(s->seed(), 1u);  // the scenario file's
}

TEST_F(AllocationRunTest, AScenarioThatIsNotThereIsBadInputAndWritesNothing) {
  AllocationRunOptions o;
  o.scenario_path = "/nonexistent.json";
  o.out = dir_ / "x";
  auto s = AllocationRun(o).run();
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, Code::kNotFound);
  EXPECT_EQ(exit_code(s.error()), 2);
  EXPECT_FALSE(fs::exists(o.out));
}

// eq. 20 is over the episode (allocation_metrics.hpp): stopping early once nothing can change
// gives the overhead, total bytes and t* of the run that goes on to the end. CBBA (which resends
// its state every step) and ACBBA (silent once settled), ideal and lossy media, 20 random
// scenarios (seeds 1-20).
TEST(AllocationRunner, TheEarlyStopChangesNoneOfTheEpisodesMetrics) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    agent::GeneratorOptions g;
    g.num_agents = 6;
    g.num_tasks = 12;
    g.seed = seed;
    g.deadline_fraction = 0.5;
    g.episode_frames = 120;
    const auto s = *agent::resolve_scenario(agent::generate_scenario(g), seed);
    for (auto algorithm : {AllocationAlgorithm::kCbba, AllocationAlgorithm::kAcbba}) {
      for (bool lossy : {false, true}) {
        RunResult r[2];
        for (bool stop : {true, false}) {
          RunOptions o;
          o.algorithm = algorithm;
          o.stop_when_settled = stop;
          LossyMediumOptions lo;
          lo.seed = seed;
          LossyMedium lossy_medium(s.num_agents(), lo);
          IdealMedium ideal(s.num_agents());
          r[stop] = lossy ? run_allocation(s, lossy_medium, o) : run_allocation(s, ideal, o);
        }
        const std::string what = "seed " + std::to_string(seed) + " " + to_string(algorithm) +
                                 (lossy ? " lossy" : " ideal");
        ASSERT_LT(r[1].steps_run, r[0].steps_run) << what << ": never stopped early";
        EXPECT_EQ(r[0].steps_run, 120) << what;
        EXPECT_EQ(r[1].total_bytes, r[0].total_bytes) << what;
        EXPECT_DOUBLE_EQ(r[1].overhead_bytes_per_step, r[0].overhead_bytes_per_step) << what;
        EXPECT_DOUBLE_EQ(r[1].overhead_bytes_per_step, r[0].total_bytes / 120.0) << what;
        EXPECT_EQ(r[1].convergence_step, r[0].convergence_step) << what;
        EXPECT_EQ(r[1].converged, r[0].converged) << what;
      }
    }
  }
}

}  // namespace
}  // namespace tacc::channel
