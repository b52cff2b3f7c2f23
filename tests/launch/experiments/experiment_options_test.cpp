// The experiments' command lines: flags to options, and what is refused before anything runs.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "launch/experiments/experiment_flags.hpp"
#include "launch/experiments/experiment_methods.hpp"
#include "launch/experiments/experiment_run.hpp"
#include "launch/experiments/sar_study.hpp"

namespace tacc::launch {
namespace {

Result<Flags> parse(std::vector<std::string> args, const ToolFlags& tool) {
  args.insert(args.begin(), tool.program);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return Flags::parse(static_cast<int>(argv.size()), argv.data(), tool);
}

Result<Flags> experiment_flags(const std::vector<std::string>& args) {
  return parse(args, experiment_tool_flags());
}

Result<Flags> sar_flags(const std::vector<std::string>& args) {
  return parse(args, sar_tool_flags());
}

TEST(ExperimentFlags, HelpListsEveryMethod) {
  const std::string help = experiment_tool_flags().help();
  for (const Method& m : all_methods()) EXPECT_NE(help.find(m.name), std::string::npos) << m.name;
  for (const ToolFlags* tool : {&experiment_tool_flags(), &sar_tool_flags()}) {
    auto f = parse({"-h"}, *tool);
    ASSERT_TRUE(f) << f.error().message;
    EXPECT_TRUE(f->help_requested());
  }
}

TEST(ExperimentMethods, AListIsTakenInItsOrderAndAnUnknownNameRefused) {
  auto all = parse_methods("");
  ASSERT_TRUE(all);
  EXPECT_EQ(all->size(), 7u);
  auto some = parse_methods("a2po,mocpo");
  ASSERT_TRUE(some);
  ASSERT_EQ(some->size(), 2u);
  EXPECT_EQ((*some)[0].name, "a2po");
  EXPECT_EQ((*some)[0].trainer_flags, (std::vector<std::string>{"--algorithm", "a2po"}));
  EXPECT_EQ((*some)[1].name, "mocpo");
  auto bad = parse_methods("mocpo,ppo");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "--methods: unknown method 'ppo'");
  EXPECT_EQ(parse_methods("mocpo,").error().message, "--methods: unknown method ''");
}

TEST(ExperimentOptions, SmokeShrinksTheDefaultsButNotWhatIsGiven) {
  auto o = experiment_options(*experiment_flags({"--scenario", "s", "--out", "o", "--smoke"}));
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->iterations, 3);
  EXPECT_EQ(o->episodes_per_iteration, 2);
  EXPECT_EQ(o->eval_seeds, "1-3");
  o = experiment_options(*experiment_flags(
      {"--scenario", "s", "--out", "o", "--smoke", "--iterations", "5", "--eval-seeds", "4-9"}));
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->iterations, 5);
  EXPECT_EQ(o->eval_seeds, "4-9");
  o = experiment_options(*experiment_flags({"--scenario", "s", "--out", "o"}));
  ASSERT_TRUE(o);
  EXPECT_EQ(o->iterations, 70);
  EXPECT_EQ(o->episodes_per_iteration, 4);
  EXPECT_EQ(o->eval_seeds, "1-20");
  EXPECT_EQ(o->reward, "conflicts");
  EXPECT_EQ(o->cost_limit_bytes, 150);
  EXPECT_EQ(o->methods.size(), 7u);
}

TEST(ExperimentOptions, BadFlagsAreNamed) {
  for (const auto& [args, starts] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--out", "o"}, "--scenario and --out are required"},
           {{"--scenario", "s", "--out", "o", "--iterations", "0"}, "--iterations"},
           {{"--scenario", "s", "--out", "o", "--eval-seeds", "9-3"}, "--eval-seeds"},
           {{"--scenario", "s", "--out", "o", "--reward", "joy"}, "--reward: must be eq3"},
           {{"--scenario", "s", "--out", "o", "--methods", "x"}, "--methods: unknown method"}}) {
    auto o = experiment_options(*experiment_flags(args));
    ASSERT_FALSE(o) << starts;
    EXPECT_EQ(o.error().message.rfind(starts, 0), 0u) << o.error().message;
  }
}

// The learning flags go to every trainer as written; a bad one is refused before any training.
TEST(ExperimentOptions, LearningFlagsArePassedOnToTheTrainers) {
  auto o = experiment_options(*experiment_flags({"--scenario", "s", "--out", "o"}));
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_TRUE(o->learning_args.empty());
  o = experiment_options(*experiment_flags({"--scenario", "s", "--out", "o", "--actor-hidden",
                                            "16", "--clip", "0.1", "--epochs", "3",
                                            "--gae-lambda", "0.9"}));
  ASSERT_TRUE(o) << o.error().message;
  // In the order of the trainer's list of learning flags.
  EXPECT_EQ(o->learning_args,
            (std::vector<std::string>{"--actor-hidden", "16", "--clip", "0.1", "--gae-lambda",
                                      "0.9", "--epochs", "3"}));
  EXPECT_NE(experiment_tool_flags().help().find("--minibatch"), std::string::npos);
  for (const auto& [flag, value] : std::vector<std::pair<std::string, std::string>>{
           {"--clip", "0"}, {"--actor-layers", "9"}, {"--entropy", "x"}}) {
    auto bad = experiment_options(*experiment_flags({"--scenario", "s", "--out", "o", flag, value}));
    ASSERT_FALSE(bad) << flag;
    EXPECT_EQ(bad.error().message.rfind(flag, 0), 0u) << bad.error().message;
  }
}

TEST(SarOptions, BudgetsAreSecondsInRange) {
  auto b = parse_budgets("0.5,1,3600");
  ASSERT_TRUE(b);
  EXPECT_EQ(*b, (std::vector<double>{0.5, 1, 3600}));
  for (const char* bad : {"0.5,-1", "0", "3601", "1,x", "1s", "", "1,", "1,,2"}) {
    auto r = parse_budgets(bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_EQ(r.error().message.rfind("--budgets: ", 0), 0u) << r.error().message;
  }
  EXPECT_NE(parse_budgets("0.5,-1").error().message.find("got '-1'"), std::string::npos);
}

TEST(SarOptions, FlagsBecomeOptions) {
  auto o = sar_options(*sar_flags({"--scenario", "s", "--policy", "p", "--out", "o", "--seed", "4",
                                   "--budgets", "0.3", "--quiet"}));
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->budgets, (std::vector<double>{0.3}));
  EXPECT_EQ(o->seed, 4u);
  EXPECT_TRUE(o->quiet);
  o = sar_options(*sar_flags({"--scenario", "s", "--policy", "p", "--out", "o"}));
  ASSERT_TRUE(o);
  EXPECT_EQ(o->budgets, (std::vector<double>{0.5, 1}));
  EXPECT_FALSE(o->seed);
  o = sar_options(*sar_flags({"--scenario", "s", "--out", "o"}));
  ASSERT_FALSE(o);
  EXPECT_EQ(o.error().message, "--policy is required");
}

}  // namespace
}  // namespace tacc::launch
