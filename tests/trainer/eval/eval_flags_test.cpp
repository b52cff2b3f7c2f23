#include "trainer/eval/eval_flags.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace tacc::trainer {
namespace {

Result<EvalCommand> parse(std::vector<std::string> args) {
  args.insert(args.begin(), "tacc_eval");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return parse_eval_flags(static_cast<int>(argv.size()), argv.data());
}

const std::vector<std::string> kBase{"--scenario", "s.json", "--seeds", "3-7", "--out", "dir"};

std::vector<std::string> with_gate(const std::string& gate) {
  std::vector<std::string> args = kBase;
  args.insert(args.end(), {"--gate", gate});
  return args;
}

TEST(EvalFlags, ReadsEveryFlag) {
  auto args = with_gate("event");
  args.insert(args.end(), {"--threads", "3", "--greedy"});
  auto c = parse(args);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->evaluation.scenario_path, "s.json");
  EXPECT_EQ(c->evaluation.first_seed, 3u);
  EXPECT_EQ(c->evaluation.last_seed, 7u);
  EXPECT_EQ(c->evaluation.threads, 3);
  EXPECT_EQ(c->evaluation.gate.kind, agent::GateKind::kEvent);
  EXPECT_TRUE(c->evaluation.gate.greedy);
  EXPECT_EQ(c->out, "dir");
  for (const char* h : {"-h", "--help"}) {
    auto help = parse({h});
    ASSERT_TRUE(help) << help.error().message;
    EXPECT_TRUE(help->help);
  }
}

TEST(EvalFlags, AlwaysTransmitIsRecordedAsAcbba) {
  for (const char* given : {"acbba", "full"}) {
    ::testing::internal::CaptureStderr();
    auto c = parse(with_gate(given));
    ::testing::internal::GetCapturedStderr();
    ASSERT_TRUE(c) << c.error().message;
    EXPECT_EQ(c->evaluation.gate.kind, agent::GateKind::kFull) << given;
    EXPECT_EQ(c->evaluation.gate_name, "acbba") << given;
  }
}

TEST(EvalFlags, BadFlagsAreNamedWithTheUsage) {
  for (const auto& [args, what] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {kBase, "--gate is required"},
           {with_gate("sometimes"), "--gate: must be always, acbba"},
           {with_gate("policy:topic"), "--gate: policy:topic is tacc_agent's"},
           {{"--scenario", "s", "--gate", "event", "--seeds", "9-1", "--out", "o"}, "--seeds"},
           {{"--scenario", "s", "--gate", "event", "--seeds", "1-2", "--out", "o", "--threads",
             "0"},
            "--threads"}}) {
    auto c = parse(args);
    ASSERT_FALSE(c) << what;
    EXPECT_EQ(c.error().code, Code::kInvalidArgument) << what;
    EXPECT_NE(c.error().message.find(what), std::string::npos) << c.error().message;
    EXPECT_NE(c.error().message.find("\nusage: tacc_eval --out DIR [--scenario FILE]"),
              std::string::npos)
        << c.error().message;
  }
  auto missing = parse(with_gate("policy:/nonexistent.pb"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, Code::kNotFound);
  EXPECT_EQ(exit_code(missing.error()), 2);
}

// --threshold T moves a policy gate's greedy rule to P(transmit) > T: the gate's policy is the
// file's with its output bias moved, and the summary names the threshold.
TEST(EvalFlags, AThresholdMovesThePolicyGatesRule) {
  const std::string file = std::string(TACC_SOURCE_DIR) + "/launch/policies/tacc_general2.pb";
  auto args = with_gate("policy:" + file);
  args.insert(args.end(), {"--greedy", "--threshold", "0.3"});
  auto c = parse(args);
  ASSERT_TRUE(c) << c.error().message;
  auto original = agent::GatePolicy::load(file);
  ASSERT_TRUE(original.ok());
  const Eigen::VectorXd& moved = c->evaluation.gate.policy->actor().parameters();
  const Eigen::VectorXd& before = original->actor().parameters();
  ASSERT_EQ(moved.size(), before.size());
  EXPECT_NEAR(moved(moved.size() - 1) - before(before.size() - 1), std::log(0.7 / 0.3), 1e-12);
  EXPECT_EQ(moved.head(moved.size() - 1), before.head(before.size() - 1));
  EXPECT_EQ(c->evaluation.gate_name, "policy:" + file + "@0.3");
  for (const auto& [extra, what] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--threshold", "1"}, "--threshold"},
           {{"--threshold", "0"}, "--threshold"},
           {{"--threshold", "x"}, "--threshold"}}) {
    auto bad = with_gate("policy:" + file);
    bad.insert(bad.end(), extra.begin(), extra.end());
    auto r = parse(bad);
    ASSERT_FALSE(r) << extra[1];
    EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().message;
  }
  auto event = with_gate("event");
  event.insert(event.end(), {"--threshold", "0.3"});
  auto r = parse(event);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("--threshold applies to a policy gate"), std::string::npos)
      << r.error().message;
  auto m = parse({"--matrix", "m.json", "--out", "o", "--threshold", "0.3"});
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("--threshold does not apply with --matrix"), std::string::npos)
      << m.error().message;
}

}  // namespace
}  // namespace tacc::trainer
