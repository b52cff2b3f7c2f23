// tacc_allocate as a user runs it: a real process, its files and its exit codes.
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "agent/scenario/scenario.hpp"
#include "idl/run_summary.pb.h"
#include "tests/integration/process_util.hpp"

namespace {

namespace fs = std::filesystem;

using tacc::testing::ProcessRun;
using tacc::testing::read_file;

ProcessRun run(const std::vector<std::string>& args) {
  return tacc::testing::run_command(tacc::testing::with({TACC_ALLOCATE_BIN}, args));
}

std::string read(const fs::path& p) { return read_file(p); }

class TaccAllocate : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tacc_allocate_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  const std::string sar_ =
      std::string(TACC_SOURCE_DIR) + "/launch/scenarios/sar_10uav_20tasks.json";
};

TEST_F(TaccAllocate, WritesTheResolvedScenarioAndASummaryOfTheDocumentedShape) {
  for (const char* algorithm : {"sga", "cbba", "acbba"}) {
    const fs::path out = dir_ / algorithm;
    const ProcessRun r =
        run({"--scenario", sar_, "--algorithm", algorithm, "--seed", "3", "--out", out.string()});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    tacc::idl::RunSummary summary;
    // Strict parse: every field the file has must be in the schema.
    ASSERT_TRUE(
        google::protobuf::util::JsonStringToMessage(read(out / "summary.json"), &summary).ok());
    EXPECT_EQ(summary.algorithm(), algorithm);
    EXPECT_TRUE(summary.converged());
    EXPECT_EQ(summary.metrics().conflict_ratio(), 0.0);
    EXPECT_EQ(summary.metrics().unassigned_tasks(), 0);
    EXPECT_EQ(summary.assignments_size(), 10);
    int tasks = 0;
    for (const auto& a : summary.assignments()) tasks += a.path_size();
    EXPECT_EQ(tasks, 20);
    const std::string json = read(out / "summary.json");
    for (const char* field : {"\"convergence_step\"", "\"total_reward\"",
                              "\"overhead_bytes_per_step\"", "\"path\"", "\"agent\""})
      EXPECT_NE(json.find(field), std::string::npos) << field;
    // The resolved scenario has every position fixed and reproduces the run's episode.
    auto resolved = tacc::agent::load_scenario_file((out / "scenario.json").string());
    ASSERT_TRUE(resolved.ok()) << resolved.error().message;
    for (const auto& t : resolved->tasks()) EXPECT_TRUE(t.position().has_fixed());
    EXPECT_EQ(resolved->seed(), 3u);
  }
  // CBBA and ACBBA over the ideal medium reach the SGA allocation.
  tacc::idl::RunSummary sga, acbba;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(read(dir_ / "sga" / "summary.json"), &sga).ok());
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(read(dir_ / "acbba" / "summary.json"), &acbba)
          .ok());
  EXPECT_DOUBLE_EQ(sga.metrics().total_reward(), acbba.metrics().total_reward());
}

TEST_F(TaccAllocate, LossyMediumIsReproducibleForOneSeed) {
  const std::vector<std::string> args{"--scenario",  sar_, "--medium", "lossy", "--loss", "0.2",
                                      "--max-delay", "3",  "--seed",   "5",     "--out"};
  ASSERT_EQ(run(tacc::testing::with(args, {(dir_ / "a").string()})).exit_code, 0);
  ASSERT_EQ(run(tacc::testing::with(args, {(dir_ / "b").string()})).exit_code, 0);
  tacc::idl::RunSummary a, b;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(read(dir_ / "a" / "summary.json"), &a).ok());
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(read(dir_ / "b" / "summary.json"), &b).ok());
  a.clear_wall_time_s();
  b.clear_wall_time_s();
  // Their provenance differs in --out alone.
  EXPECT_NE(a.provenance().command_line(), b.provenance().command_line());
  a.mutable_provenance()->clear_command_line();
  b.mutable_provenance()->clear_command_line();
  EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString());
  EXPECT_TRUE(a.valid());
  EXPECT_EQ(a.provenance().tool(), "tacc_allocate");
  EXPECT_EQ(a.provenance().seed(), 5u);
  EXPECT_NE(a.medium().find("lossy"), std::string::npos);
}

TEST_F(TaccAllocate, BadInputExitsWithCode2AndNamesTheProblem) {
  const std::string out = (dir_ / "x").string();
  ProcessRun r = run({"--scenario", sar_, "--algorithm", "greedy", "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--algorithm: must be sga, cbba or acbba, got 'greedy'"),
            std::string::npos)
      << r.output;
  r = run({"--scenario", sar_, "--loss", "1.5", "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--loss"), std::string::npos);
  r = run({"--scenario", sar_, "--bogus", "1", "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown flag --bogus"), std::string::npos);
  r = run({"--scenario", "/nonexistent.json", "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("cannot open scenario file"), std::string::npos);

  fs::create_directories(dir_);
  std::string bad = read(sar_);
  const auto at = bad.find("\"speed_mps\": 25.0");
  ASSERT_NE(at, std::string::npos);
  bad.replace(at, 17, "\"speed_mps\": -3");
  std::ofstream(dir_ / "bad.json") << bad;
  r = run({"--scenario", (dir_ / "bad.json").string(), "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("agents[0].speed_mps: must be > 0, got -3"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "x" / "summary.json"));
}

}  // namespace
