#include "trainer/eval/eval_flags.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace tacc::trainer
