#include "agent/dds/agent_flags.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace tacc::agent {
namespace {

Result<AgentClientOptions> parse(std::vector<std::string> args) {
  args.insert(args.begin(), "tacc_agent");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return parse_agent_flags(static_cast<int>(argv.size()), argv.data());
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(AgentFlags, TakesTheDefaultsOfTheDocumentedCommandLine) {
  auto o = parse({"--node", "3", "--scenario", "s.json"});
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->node, 3);
  EXPECT_EQ(o->scenario_path, "s.json");
  EXPECT_EQ(o->domain, 0);
  EXPECT_EQ(o->profile, "");
  EXPECT_EQ(o->run_id, 0u);
  EXPECT_EQ(o->timeout_s, 30.0);
  EXPECT_EQ(o->gate.kind, GateKind::kAlways);
  EXPECT_EQ(o->episodes, 1);
  EXPECT_FALSE(o->experience || o->greedy || o->quiet || o->help);
}

TEST(AgentFlags, ReadsEveryFlag) {
  auto o = parse({"--node=7", "--scenario", "s.json", "--domain", "12", "--profile", "p.xml",
                  "--run-id", "99", "--timeout-s", "2.5", "--gate", "policy:topic", "--episodes",
                  "0", "--experience", "--greedy", "--quiet"});
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->node, 7);
  EXPECT_EQ(o->domain, 12);
  EXPECT_EQ(o->profile, "p.xml");
  EXPECT_EQ(o->run_id, 99u);
  EXPECT_EQ(o->timeout_s, 2.5);
  EXPECT_EQ(o->gate.kind, GateKind::kPolicy);
  EXPECT_EQ(o->gate.policy, nullptr);  // from the topic
  EXPECT_EQ(o->episodes, 0);
  EXPECT_TRUE(o->experience && o->greedy && o->quiet);
  auto random = parse({"--node", "0", "--scenario", "s.json", "--gate", "random:0.25"});
  ASSERT_TRUE(random) << random.error().message;
  EXPECT_EQ(random->gate.kind, GateKind::kRandom);
  EXPECT_EQ(random->gate.probability, 0.25);
}

TEST(AgentFlags, HelpNeedsNothingElse) {
  for (const char* h : {"--help", "-h"}) {
    auto o = parse({h});
    ASSERT_TRUE(o) << h;
    EXPECT_TRUE(o->help) << h;
  }
}

TEST(AgentFlags, AlwaysTransmitIsAcbbaAndFullIsItsDeprecatedAlias) {
  auto o = parse({"--node", "1", "--scenario", "s.json", "--gate", "acbba"});
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->gate.kind, GateKind::kFull);
  ::testing::internal::CaptureStderr();
  auto full = parse({"--node", "1", "--scenario", "s.json", "--gate", "full"});
  const std::string warned = ::testing::internal::GetCapturedStderr();
  ASSERT_TRUE(full) << full.error().message;
  EXPECT_EQ(full->gate.kind, GateKind::kFull);
  EXPECT_TRUE(has(warned, "--gate full is deprecated")) << warned;
  EXPECT_TRUE(has(warned, "--gate acbba")) << warned;
}

TEST(AgentFlags, AMalformedCommandLineGetsTheUsage) {
  for (const auto& [args, what] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--node", "1", "--scenario", "s.json", "--bogus", "1"}, "unknown flag --bogus"},
           {{"--node", "1", "--scenario"}, "--scenario needs a value"},
           {{"--node", "1", "--scenario", "s.json", "--quiet=1"}, "--quiet takes no value"},
           {{"--scenario", "s.json"}, "--node and --scenario are required"},
           {{"--node", "1"}, "--node and --scenario are required"}}) {
    auto o = parse(args);
    ASSERT_FALSE(o) << what;
    EXPECT_EQ(o.error().code, Code::kInvalidArgument) << what;
    EXPECT_TRUE(has(o.error().message, what)) << o.error().message;
    EXPECT_TRUE(has(o.error().message, "\nusage: tacc_agent --node N")) << o.error().message;
    EXPECT_EQ(exit_code(o.error()), 2);
  }
}

TEST(AgentFlags, EveryBadValueNamesItsFlag) {
  for (const auto& [flag, value] :
       std::vector<std::pair<std::string, std::string>>{{"--node", "-1"},
                                                        {"--node", "4096"},
                                                        {"--node", "one"},
                                                        {"--domain", "233"},
                                                        {"--run-id", "-5"},
                                                        {"--timeout-s", "0"},
                                                        {"--timeout-s", "soon"},
                                                        {"--episodes", "-1"},
                                                        {"--gate", "sometimes"},
                                                        {"--gate", "random:2"}}) {
    std::vector<std::string> args{"--node", "1", "--scenario", "s.json"};
    if (flag == "--node") args.erase(args.begin(), args.begin() + 2);
    args.insert(args.end(), {flag, value});
    auto o = parse(args);
    ASSERT_FALSE(o) << flag << " " << value;
    EXPECT_EQ(o.error().code, Code::kInvalidArgument) << flag << " " << value;
    EXPECT_TRUE(has(o.error().message, flag)) << o.error().message;
    EXPECT_FALSE(has(o.error().message, "usage:")) << o.error().message;
    EXPECT_EQ(exit_code(o.error()), 2);
  }
}

TEST(AgentFlags, AMissingPolicyFileIsNotFound) {
  auto o = parse({"--node", "1", "--scenario", "s.json", "--gate", "policy:/nonexistent.pb"});
  ASSERT_FALSE(o);
  EXPECT_EQ(o.error().code, Code::kNotFound);
  EXPECT_TRUE(has(o.error().message, "--gate")) << o.error().message;
  EXPECT_TRUE(has(o.error().message, "cannot open policy file")) << o.error().message;
  EXPECT_EQ(exit_code(o.error()), 2);
}

TEST(AgentFlags, ExperienceAndGreedyNeedAPolicyGate) {
  for (const std::string flag : {"--experience", "--greedy"}) {
    auto o = parse({"--node", "1", "--scenario", "s.json", "--gate", "event", flag});
    ASSERT_FALSE(o) << flag;
    EXPECT_EQ(o.error().code, Code::kInvalidArgument);
    EXPECT_EQ(o.error().message, flag + " needs a policy gate");
  }
}

}  // namespace
}  // namespace tacc::agent
