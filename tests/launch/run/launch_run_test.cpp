#include "launch/run/launch_run.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "launch/run/launch_flags.hpp"

namespace tacc::launch {
namespace {

namespace fs = std::filesystem;

const std::string kSar = std::string(TACC_SOURCE_DIR) + "/launch/scenarios/sar_10uav_20tasks.json";

Result<Flags> parse(std::vector<std::string> args) {
  args.insert(args.begin(), "tacc_launch");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return Flags::parse(static_cast<int>(argv.size()), argv.data(), launch_tool_flags());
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

// They were passed on unchecked: the launcher started every agent before the channel refused them.
TEST(LaunchOptions, TheChannelsFlagsAreCheckedWithItsRanges) {
  for (const auto& [flag, value] :
       std::vector<std::pair<std::string, std::string>>{{"--frames", "-5"},
                                                        {"--frames", "10000001"},
                                                        {"--scale", "0"},
                                                        {"--scale", "fast"},
                                                        {"--barrier-timeout-ms", "0"},
                                                        {"--discovery-timeout-s", "0"}}) {
    auto f = parse({"--scenario", "s", "--out", "o", flag, value});
    ASSERT_TRUE(f) << f.error().message;
    auto o = launch_options(*f);
    ASSERT_FALSE(o) << flag << " " << value;
    EXPECT_EQ(o.error().code, Code::kInvalidArgument);
    EXPECT_EQ(o.error().message.rfind(flag + ":", 0), 0u) << o.error().message;
  }
}

TEST(LaunchOptions, HelpAndVersionNeedNothingElse) {
  for (const char* h : {"-h", "--help"}) {
    auto f = parse({h});
    ASSERT_TRUE(f) << f.error().message;
    EXPECT_TRUE(f->help_requested());
  }
  const std::string usage = launch_tool_flags().usage();
  for (const std::string& name : launch_tool_flags().names())
    EXPECT_NE(usage.find("--" + name), std::string::npos) << name << "\n" << usage;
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

TEST_F(LaunchRunCreate, RefusesABadProfileBeforeStartingAnything) {
  fs::create_directories(dir_);
  std::ofstream(dir_ / "other.xml") << "<profiles><participant profile_name=\"x\"/></profiles>";
  for (const auto& [profile, code] :
       std::vector<std::pair<fs::path, Code>>{{dir_ / "missing.xml", Code::kNotFound},
                                              {dir_, Code::kNotFound},
                                              {dir_ / "other.xml", Code::kInvalidArgument}}) {
    options_.profile = profile.string();
    auto r = LaunchRun::create(options_);
    ASSERT_FALSE(r) << profile;
    EXPECT_EQ(r.error().code, code) << r.error().message;
    EXPECT_EQ(exit_code(r.error()), 2);
    EXPECT_EQ(r.error().message.rfind("--profile: " + profile.string(), 0), 0u)
        << r.error().message;
    EXPECT_FALSE(fs::exists(dir_ / "run"));
  }
  options_.profile = std::string(TACC_SOURCE_DIR) + "/launch/dds/tacc_profiles.xml";
  EXPECT_TRUE(LaunchRun::create(options_)) << "the shipped profile";
}

TEST_F(LaunchRunCreate, PassesTheGateOnSpelledOnce) {
  options_.gate = "policy:topic";  // was rewritten into policy:<cwd>/topic
  auto r = LaunchRun::create(options_);
  ASSERT_TRUE(r) << r.error().message;
  auto gate_of = [](const std::vector<std::string>& args) {
    for (size_t i = 0; i + 1 < args.size(); ++i)
      if (args[i] == "--gate") return args[i + 1];
    return std::string();
  };
  EXPECT_EQ(gate_of((*r)->channel_command()), "policy:topic");
  r.value().reset();
  options_.gate = "full";
  ::testing::internal::CaptureStderr();
  r = LaunchRun::create(options_);
  const std::string warned = ::testing::internal::GetCapturedStderr();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(gate_of((*r)->channel_command()), "acbba");
  EXPECT_NE(warned.find("--gate full is deprecated"), std::string::npos) << warned;
  r.value().reset();
  options_.gate = "policy:" + std::string(TACC_SOURCE_DIR) + "/launch/policies/swarm_30uav.pb";
  r = LaunchRun::create(options_);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(gate_of((*r)->channel_command()), *options_.gate);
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
