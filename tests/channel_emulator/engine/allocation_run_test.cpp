#include "channel_emulator/engine/allocation_run.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "agent/common/json_output.hpp"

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

}  // namespace
}  // namespace tacc::channel
