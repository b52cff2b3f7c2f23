#include "channel_emulator/record/allocation_summary.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "agent/common/json_output.hpp"

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::channel {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class AllocationSummaryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tacc_allocation_summary_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    auto file = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) +
                                          "/launch/scenarios/sar_10uav_20tasks.json");
    ASSERT_TRUE(file);
    auto resolved = agent::resolve_scenario(*file, 3);
    ASSERT_TRUE(resolved);
    scenario_ = *resolved;
    summary_.set_algorithm("cbba");
    summary_.set_medium("ideal");
    summary_.set_seed(3);
    summary_.mutable_metrics()->set_total_bytes(int64_t{1} << 40);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  agent::Scenario scenario_;
  idl::RunSummary summary_;
};

TEST_F(AllocationSummaryTest, WritesTheResolvedScenarioAndTheSummaryIntoANewDirectory) {
  const fs::path out = dir_ / "a" / "b";
  ASSERT_TRUE(write_allocation_summary(out, scenario_, summary_));
  EXPECT_EQ(read(out / "summary.json"), to_json_file_text(summary_));
  EXPECT_EQ(read(out / "scenario.json"), agent::to_json(agent::to_proto(scenario_)));
  // 64-bit integers as JSON numbers, for scripts.
  EXPECT_NE(read(out / "summary.json").find("\"total_bytes\": 1099511627776"), std::string::npos);
  // Written again: replaced, not appended.
  summary_.set_medium("lossy");
  ASSERT_TRUE(write_allocation_summary(out, scenario_, summary_));
  EXPECT_EQ(read(out / "summary.json"), to_json_file_text(summary_));
}

TEST_F(AllocationSummaryTest, FailuresAreIoErrorsNamingTheDirectory) {
  fs::create_directories(dir_);
  std::ofstream(dir_ / "file") << "x";
  auto st = write_allocation_summary(dir_ / "file" / "out", scenario_, summary_);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, Code::kIoError);
  EXPECT_EQ(exit_code(st.error()), 1);
  EXPECT_EQ(st.message().rfind("cannot create \"" + (dir_ / "file" / "out").string() + "\": ", 0),
            0u)
      << st.message();

  fs::create_directories(dir_ / "out" / "summary.json");  // a directory where the file goes
  st = write_allocation_summary(dir_ / "out", scenario_, summary_);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, Code::kIoError);
  EXPECT_EQ(st.message(), "cannot write into \"" + (dir_ / "out").string() + "\"");
}

}  // namespace
}  // namespace tacc::channel
