#include "channel_emulator/engine/allocate_flags.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace tacc::channel {
namespace {

Result<AllocationRunOptions> parse(std::vector<std::string> args) {
  args.insert(args.begin(), "tacc_allocate");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return parse_allocate_flags(static_cast<int>(argv.size()), argv.data());
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(AllocateFlags, TakesTheDefaultsOfTheDocumentedCommandLine) {
  auto o = parse({"--scenario", "s.json", "--out", "dir"});
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->scenario_path, "s.json");
  EXPECT_EQ(o->out, "dir");
  EXPECT_EQ(o->run.algorithm, AllocationAlgorithm::kAcbba);
  EXPECT_EQ(o->run.acbba_rules, agent::AcbbaRules::kTotalOrder);
  EXPECT_EQ(o->run.acbba_refresh_period_steps, 0);
  EXPECT_EQ(o->run.max_steps, 0);
  EXPECT_TRUE(o->run.stop_when_settled);
  EXPECT_FALSE(o->seed);
  EXPECT_EQ(o->medium, MediumKind::kIdeal);
  EXPECT_EQ(o->loss, 0.2);
  EXPECT_EQ(o->max_delay_steps, 3);
  EXPECT_FALSE(o->medium_seed);
  EXPECT_FALSE(o->help);
}

TEST(AllocateFlags, ReadsEveryFlag) {
  auto o = parse({"--scenario",  "s.json", "--out",         "dir",   "--algorithm",    "cbba",
                  "--seed",      "4",      "--medium",      "lossy", "--loss",         "0.5",
                  "--max-delay", "7",      "--medium-seed", "9",     "--acbba-rules",  "paper",
                  "--refresh",   "5",      "--max-steps",   "300",   "--no-early-stop"});
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->run.algorithm, AllocationAlgorithm::kCbba);
  EXPECT_EQ(o->run.acbba_rules, agent::AcbbaRules::kPaper);
  EXPECT_EQ(o->run.acbba_refresh_period_steps, 5);
  EXPECT_EQ(o->run.max_steps, 300);
  EXPECT_FALSE(o->run.stop_when_settled);
  ASSERT_TRUE(o->seed && o->medium_seed);
  EXPECT_EQ(*o->seed, 4u);
  EXPECT_EQ(*o->medium_seed, 9u);
  EXPECT_EQ(o->medium, MediumKind::kLossy);
  EXPECT_EQ(o->loss, 0.5);
  EXPECT_EQ(o->max_delay_steps, 7);
  auto help = parse({"--help"});
  ASSERT_TRUE(help);
  EXPECT_TRUE(help->help);
}

TEST(AllocateFlags, EveryErrorNamesItsFlagAndIsFollowedByTheUsage) {
  const std::vector<std::string> base{"--scenario", "s.json", "--out", "dir"};
  for (const auto& [extra, what] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--bogus", "1"}, "unknown flag --bogus"},
           {{"--algorithm", "greedy"}, "--algorithm: must be sga, cbba or acbba, got 'greedy'"},
           {{"--acbba-rules", "mine"}, "--acbba-rules: must be total-order or paper, got 'mine'"},
           {{"--refresh", "-1"}, "--refresh"},
           {{"--max-steps", "x"}, "--max-steps"},
           {{"--loss", "1.5"}, "--loss"},
           {{"--max-delay", "0"}, "--max-delay"},
           {{"--seed", "-4"}, "--seed"},
           {{"--medium-seed", "s"}, "--medium-seed"},
           {{"--medium", "ether"}, "--medium: must be ideal or lossy, got 'ether'"}}) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    auto o = parse(args);
    ASSERT_FALSE(o) << what;
    EXPECT_EQ(o.error().code, Code::kInvalidArgument) << what;
    EXPECT_TRUE(has(o.error().message, what)) << o.error().message;
    EXPECT_TRUE(has(o.error().message, "\nusage: tacc_allocate --scenario FILE")) << what;
    EXPECT_EQ(exit_code(o.error()), 2);
  }
  auto no_scenario = parse({"--out", "dir"});
  ASSERT_FALSE(no_scenario);
  EXPECT_TRUE(has(no_scenario.error().message, "--scenario is required"));
  auto no_out = parse({"--scenario", "s.json"});
  ASSERT_FALSE(no_out);
  EXPECT_TRUE(has(no_out.error().message, "--out is required"));
}

}  // namespace
}  // namespace tacc::channel
