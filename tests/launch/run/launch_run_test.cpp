#include "launch/run/launch_run.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace tacc::launch {
namespace {

namespace fs = std::filesystem;

const std::string kSar = std::string(TACC_SOURCE_DIR) + "/launch/scenarios/sar_10uav_20tasks.json";

Result<Flags> parse(std::vector<std::string> args) {
  args.insert(args.begin(), "tacc_launch");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return Flags::parse(static_cast<int>(argv.size()), argv.data(),
                      {"scenario", "out", "clock", "nodes", "seed", "frames", "scale", "profile",
                       "barrier-timeout-ms", "discovery-timeout-s", "domain", "gate"},
                      {"quiet", "help"});
}

TEST(LaunchOptions, FlagsBecomeOptionsWithTheChannelsOwnPassedOn) {
  auto f = parse({"--scenario", "s.json", "--out", "o", "--seed", "7", "--domain", "12", "--scale",
                  "4", "--frames", "10", "--gate", "event", "--quiet"});
  ASSERT_TRUE(f) << f.error().message;
  auto o = launch_options(*f);
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->scenario, "s.json");
  EXPECT_EQ(o->out, fs::path("o"));
  EXPECT_EQ(o->clock, "virtual");
  EXPECT_EQ(o->nodes, "process");
  EXPECT_EQ(o->seed, 7u);
  EXPECT_EQ(o->domain, 12);
  EXPECT_EQ(o->gate, "event");
  EXPECT_FALSE(o->profile);
  EXPECT_TRUE(o->quiet);
  using Flag = std::pair<std::string, std::string>;
  EXPECT_EQ(o->channel_flags, (std::vector<Flag>{{"frames", "10"}, {"scale", "4"}}));
}

TEST(LaunchOptions, BadFlagsAreNamed) {
  auto o = launch_options(*parse({"--out", "o"}));
  ASSERT_FALSE(o);
  EXPECT_EQ(o.error().message, "--scenario and --out are required");
  o = launch_options(*parse({"--scenario", "s", "--out", "o", "--domain", "400"}));
  ASSERT_FALSE(o);
  EXPECT_EQ(o.error().message.rfind("--domain", 0), 0u) << o.error().message;
  o = launch_options(*parse({"--scenario", "s", "--out", "o", "--seed", "x"}));
  ASSERT_FALSE(o);
  EXPECT_EQ(o.error().message.rfind("--seed", 0), 0u) << o.error().message;
}

class LaunchRunCreate : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tacc_launch_run_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    options_.scenario = kSar;
    options_.out = dir_ / "run";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  LaunchOptions options_;
};

TEST_F(LaunchRunCreate, RefusesBadInputBeforeStartingAnything) {
  options_.nodes = "mixed:11";
  auto r = LaunchRun::create(options_);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Code::kInvalidArgument);
  EXPECT_NE(r.error().message.find("--nodes: mixed:K needs 0 <= K <= 10"), std::string::npos)
      << r.error().message;
  options_.nodes = "process";
  options_.clock = "sundial";
  r = LaunchRun::create(options_);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "--clock: must be virtual or realtime, got 'sundial'");
  EXPECT_FALSE(fs::exists(dir_ / "run"));
  options_.clock = "virtual";
  options_.gate = "policy:/nonexistent.pb";
  r = LaunchRun::create(options_);
  ASSERT_FALSE(r);
  EXPECT_EQ(exit_code(r.error()), 2);
  EXPECT_NE(r.error().message.find("cannot open policy file"), std::string::npos);
  options_.gate.reset();
  options_.scenario = "/nonexistent.json";
  r = LaunchRun::create(options_);
  ASSERT_FALSE(r);
  EXPECT_EQ(exit_code(r.error()), 2);
  EXPECT_NE(r.error().message.find("cannot open scenario file"), std::string::npos);
}

TEST_F(LaunchRunCreate, MakesTheRunDirectoryAndTakesADomain) {
  auto r = LaunchRun::create(options_);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(fs::is_directory(dir_ / "run" / "logs"));
  EXPECT_EQ((*r)->summary_path(), fs::absolute(dir_ / "run" / "summary.json"));
  fs::create_directories(dir_);
  std::ofstream(dir_ / "file") << "x";
  options_.out = dir_ / "file" / "run";  // under a file: cannot be made
  auto bad = LaunchRun::create(options_);
  ASSERT_FALSE(bad);
  EXPECT_EQ(exit_code(bad.error()), 1);
  EXPECT_EQ(bad.error().message.rfind("cannot create \"", 0), 0u) << bad.error().message;
}

}  // namespace
}  // namespace tacc::launch
