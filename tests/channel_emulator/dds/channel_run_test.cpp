// ChannelRun with virtual nodes only (no DDS), and what it refuses before DDS.
#include "channel_emulator/dds/channel_run.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "agent/scenario/scenario.hpp"

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::channel {
namespace {

namespace fs = std::filesystem;

const std::string kSar = std::string(TACC_SOURCE_DIR) + "/launch/scenarios/sar_10uav_20tasks.json";

class ChannelRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tacc_channel_run_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  ChannelRunOptions options(const std::string& scenario, const std::string& nodes) const {
    ChannelRunOptions o;
    o.scenario_path = scenario;
    o.out = dir_ / "run";
    o.nodes = nodes;
    o.frames = 30;
    o.quiet = true;
    o.discovery_timeout_s = 0.1;
    return o;
  }

  fs::path dir_;
};

TEST_F(ChannelRunTest, RunsVirtualNodesAndWritesTheRunDirectory) {
  auto s = ChannelRun(options(kSar, "virtual"), nullptr).run();
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->scenario(), "sar_10uav_20tasks");
  EXPECT_EQ(s->steps_run(), 30);
  EXPECT_EQ(s->seed(), 1u);  // the scenario file's
  for (const char* f : {"scenario.json", "record.pb", "frames.csv", "summary.json"})
    EXPECT_TRUE(fs::exists(dir_ / "run" / f)) << f;
}

TEST_F(ChannelRunTest, RefusesWhatDoesNotFitTheScenario) {
  auto missing = ChannelRun(options("/nonexistent.json", "virtual"), nullptr).run();
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, Code::kNotFound);
  EXPECT_EQ(exit_code(missing.error()), 2);

  auto nodes = ChannelRun(options(kSar, "mixed:11"), nullptr).run();
  ASSERT_FALSE(nodes);
  EXPECT_EQ(nodes.error().code, Code::kInvalidArgument);
  EXPECT_EQ(nodes.error().message.rfind("--nodes: mixed:K needs 0 <= K <= 10, got 'mixed:11'\n"
                                        "usage: tacc_channel",
                                        0),
            0u)
      << nodes.error().message;
  EXPECT_FALSE(fs::exists(dir_ / "run"));
}

TEST_F(ChannelRunTest, RefusesFramesLargerThanTheWireTypesBeforeDds) {
  auto file = agent::load_scenario_file(kSar);
  ASSERT_TRUE(file);
  file->mutable_channel()->set_mtu_bits(4000);  // 64 slots x 4000 bits = 32000 bytes a frame
  const fs::path big = dir_ / "big.json";
  std::ofstream(big) << agent::to_json(*file);
  auto s = ChannelRun(options(big.string(), "process"), nullptr).run();
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, Code::kInvalidArgument);
  EXPECT_NE(s.error().message.find("more than the DDS wire types hold"), std::string::npos)
      << s.error().message;
  EXPECT_EQ(exit_code(s.error()), 2);
}

TEST_F(ChannelRunTest, VirtualNodesWithoutAPolicyFileAreBadInput) {
  // policy:topic is for tacc_agent processes, which follow the trainer's weights topic; a virtual
  // node has no topic to follow, so the run is refused as bad input (exit 2), not a crash (1).
  ChannelRunOptions o = options(kSar, "virtual");
  auto gate = agent::parse_gate("policy:topic");
  ASSERT_TRUE(gate);
  o.gate = *gate;
  auto s = ChannelRun(o, nullptr).run();
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, Code::kInvalidArgument);
  EXPECT_NE(s.error().message.find("virtual nodes need a policy file"), std::string::npos)
      << s.error().message;
  EXPECT_EQ(exit_code(s.error()), 2);
}

}  // namespace
}  // namespace tacc::channel
