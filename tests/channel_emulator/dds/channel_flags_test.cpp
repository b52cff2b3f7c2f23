#include "channel_emulator/dds/channel_flags.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace tacc::channel {
namespace {

Result<ChannelRunOptions> parse(std::vector<std::string> args) {
  args.insert(args.begin(), "tacc_channel");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return parse_channel_flags(static_cast<int>(argv.size()), argv.data());
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(ChannelFlags, TakesTheDefaultsOfTheDocumentedCommandLine) {
  auto o = parse({"--scenario", "s.json", "--out", "dir"});
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->scenario_path, "s.json");
  EXPECT_EQ(o->out, "dir");
  EXPECT_FALSE(o->seed);
  EXPECT_EQ(o->nodes, "scenario");
  EXPECT_EQ(o->clock, ClockMode::kVirtual);
  EXPECT_EQ(o->realtime_scale, 1.0);
  EXPECT_EQ(o->frames, 0);
  EXPECT_EQ(o->domain, 0);
  EXPECT_EQ(o->barrier_timeout_ms, 2000);
  EXPECT_EQ(o->discovery_timeout_s, 20.0);
  EXPECT_EQ(o->run_id, 0u);
  EXPECT_EQ(o->gate.kind, agent::GateKind::kAlways);
  EXPECT_TRUE(o->lookahead);
  EXPECT_FALSE(o->quiet || o->help);
}

TEST(ChannelFlags, ReadsEveryFlag) {
  auto o = parse({"--scenario",
                  "s.json",
                  "--out",
                  "dir",
                  "--seed",
                  "0",
                  "--nodes",
                  "mixed:3",
                  "--clock",
                  "realtime",
                  "--scale",
                  "2.5",
                  "--frames",
                  "40",
                  "--domain",
                  "9",
                  "--profile",
                  "p.xml",
                  "--barrier-timeout-ms",
                  "150",
                  "--discovery-timeout-s",
                  "4",
                  "--run-id",
                  "123",
                  "--gate",
                  "event",
                  "--lookahead",
                  "off",
                  "--quiet"});
  ASSERT_TRUE(o) << o.error().message;
  ASSERT_TRUE(o->seed);
  EXPECT_EQ(*o->seed, 0u);
  EXPECT_EQ(o->nodes, "mixed:3");
  EXPECT_EQ(o->clock, ClockMode::kRealtime);
  EXPECT_EQ(o->realtime_scale, 2.5);
  EXPECT_EQ(o->frames, 40);
  EXPECT_EQ(o->domain, 9);
  EXPECT_EQ(o->profile, "p.xml");
  EXPECT_EQ(o->barrier_timeout_ms, 150);
  EXPECT_EQ(o->discovery_timeout_s, 4.0);
  EXPECT_EQ(o->run_id, 123u);
  EXPECT_EQ(o->gate.kind, agent::GateKind::kEvent);
  EXPECT_FALSE(o->lookahead);
  EXPECT_TRUE(o->quiet);
  auto help = parse({"--help"});
  ASSERT_TRUE(help);
  EXPECT_TRUE(help->help);
}

TEST(ChannelFlags, EveryErrorNamesItsFlagAndIsFollowedByTheUsage) {
  const std::vector<std::string> base{"--scenario", "s.json", "--out", "dir"};
  for (const auto& [extra, what] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--bogus", "1"}, "unknown flag --bogus"},
           {{"--seed", "-1"}, "--seed"},
           {{"--frames", "10000001"}, "--frames"},
           {{"--scale", "0"}, "--scale"},
           {{"--domain", "233"}, "--domain"},
           {{"--barrier-timeout-ms", "0"}, "--barrier-timeout-ms"},
           {{"--discovery-timeout-s", "x"}, "--discovery-timeout-s"},
           {{"--run-id", "r"}, "--run-id"},
           {{"--gate", "policy:/nonexistent.pb"}, "--gate"},
           {{"--gate", "sometimes"}, "--gate"},
           {{"--lookahead", "yes"}, "--lookahead: must be on or off, got 'yes'"},
           {{"--greedy"}, "--greedy: needs --gate policy:FILE"},
           {{"--clock", "sundial"}, "--clock: must be virtual or realtime, got 'sundial'"}}) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    auto o = parse(args);
    ASSERT_FALSE(o) << what;
    EXPECT_EQ(o.error().code, Code::kInvalidArgument) << what;
    EXPECT_TRUE(has(o.error().message, what)) << o.error().message;
    EXPECT_TRUE(has(o.error().message, "\nusage: tacc_channel --scenario FILE")) << what;
    EXPECT_NE(o.error().message.back(), '\n');  // the program ends the line
    EXPECT_EQ(exit_code(o.error()), 2);
  }
  for (const auto& args :
       std::vector<std::vector<std::string>>{{"--scenario", "s.json"}, {"--out", "dir"}}) {
    auto o = parse(args);
    ASSERT_FALSE(o);
    EXPECT_TRUE(has(o.error().message, "--scenario and --out are required"));
  }
}

TEST(ChannelFlags, GreedyMakesThePolicyGateTakeItsMoreLikelyAction) {
  const std::string gate = "policy:" TACC_SOURCE_DIR "/launch/policies/sar_10uav_20tasks.pb";
  auto sampled = parse({"--scenario", "s.json", "--out", "dir", "--gate", gate});
  ASSERT_TRUE(sampled) << sampled.error().message;
  EXPECT_FALSE(sampled->gate.greedy);
  auto greedy = parse({"--scenario", "s.json", "--out", "dir", "--gate", gate, "--greedy"});
  ASSERT_TRUE(greedy) << greedy.error().message;
  EXPECT_TRUE(greedy->gate.greedy);
  EXPECT_EQ(greedy->gate.kind, agent::GateKind::kPolicy);
}

TEST(ChannelFlags, AlwaysTransmitIsRecordedAsAcbbaWhicheverSpellingWasGiven) {
  for (const char* given : {"acbba", "full"}) {
    ::testing::internal::CaptureStderr();
    auto o = parse({"--scenario", "s.json", "--out", "dir", "--gate", given});
    const std::string warned = ::testing::internal::GetCapturedStderr();
    ASSERT_TRUE(o) << o.error().message;
    EXPECT_EQ(o->gate.kind, agent::GateKind::kFull) << given;
    EXPECT_EQ(o->gate_spec, "acbba") << given;
    EXPECT_EQ(has(warned, "deprecated"), std::string(given) == "full") << warned;
  }
}

TEST(ChannelFlags, HelpShowsTheDefaultsTheRunUses) {
  const ChannelRunOptions defaults;
  const ToolFlags& tool = channel_tool_flags();
  EXPECT_EQ(tool.find("scale")->default_text, "1");
  EXPECT_EQ(std::stod(tool.find("scale")->default_text), defaults.realtime_scale);
  EXPECT_EQ(std::stoi(tool.find("frames")->default_text), defaults.frames);
  EXPECT_EQ(std::stoi(tool.find("barrier-timeout-ms")->default_text), defaults.barrier_timeout_ms);
  EXPECT_EQ(std::stod(tool.find("discovery-timeout-s")->default_text),
            defaults.discovery_timeout_s);
  EXPECT_EQ(tool.find("nodes")->default_text, defaults.nodes);
  EXPECT_EQ(tool.find("gate")->default_text, defaults.gate_spec);
  EXPECT_EQ(std::stoi(tool.find("domain")->default_text), defaults.domain);
  auto h = parse({"-h"});
  ASSERT_TRUE(h);
  EXPECT_TRUE(h->help);
}

}  // namespace
}  // namespace tacc::channel
