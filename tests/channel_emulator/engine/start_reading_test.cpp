// The start reading (reward.distance: "start") reproduces the results of before issue 10 byte for
// byte: frames.csv of emulator runs with virtual nodes and tacc_allocate's paths, against
// digests (FNV-1a 64) taken from the build before the path reading existed (commit 60831d2) with
// the same runs: `tacc_launch --nodes virtual --quiet` with the seeds and gates below, and
// `tacc_allocate --scenario launch/scenarios/swarm_30uav.json --seed 4 --medium lossy --loss 0.2
// --max-delay 3 --refresh 5` for sga, cbba and acbba (the paths of summary.json, agents joined
// by ';', tasks by ',').
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "agent/gate/gate.hpp"
#include "agent/scenario/scenario.hpp"
#include "channel_emulator/engine/allocation_runner.hpp"
#include "channel_emulator/engine/emulation.hpp"

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::channel {
namespace {

namespace fs = std::filesystem;

std::string fnv1a64(const std::string& bytes) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

agent::Scenario shipped(const std::string& name, uint64_t seed) {
  auto file = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) + "/launch/scenarios/" + name);
  EXPECT_TRUE(file.ok());
  file->mutable_reward()->set_distance("start");
  auto s = agent::resolve_scenario(*file, seed);
  EXPECT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->distance_reading, agent::DistanceReading::kStart);
  return *s;
}

std::string frames_digest(const std::string& scenario, uint64_t seed, const std::string& gate) {
  const auto s = shipped(scenario, seed);
  const fs::path dir =
      fs::temp_directory_path() / ("tacc_start_reading_" + std::to_string(::getpid()) + "_" + gate);
  fs::remove_all(dir);
  EmulationOptions o;
  o.out = dir;
  o.seed = seed;
  o.quiet = true;
  auto g = agent::parse_gate(gate);
  EXPECT_TRUE(g.ok());
  std::vector<int> ids(s.num_agents());
  for (int i = 0; i < s.num_agents(); ++i) ids[i] = i;
  std::vector<std::unique_ptr<NodeHost>> hosts;
  hosts.push_back(std::make_unique<VirtualHost>(s, ids, seed, *g));
  auto summary =
      run_emulation(s, o, std::vector<agent::NodeKind>(s.num_agents(), agent::NodeKind::kVirtual),
                    std::move(hosts));
  EXPECT_TRUE(summary.ok()) << summary.error().message;
  std::ifstream in(dir / "frames.csv");
  std::stringstream buf;
  buf << in.rdbuf();
  fs::remove_all(dir);
  return fnv1a64(buf.str());
}

TEST(StartReading, EmulatorFramesAreByteIdenticalToBeforeIssue10) {
  EXPECT_EQ(frames_digest("sar_10uav_20tasks.json", 1, "always"), "cc84fa289672de36");
  EXPECT_EQ(frames_digest("swarm_30uav.json", 3, "event"), "2d69175f3dc53f17");
  EXPECT_EQ(frames_digest("swarm_30uav.json", 5, "full"), "44fd5c9575d097c2");
}

TEST(StartReading, AllocationPathsAreThoseOfBeforeIssue10) {
  const auto s = shipped("swarm_30uav.json", 4);
  for (auto algorithm :
       {AllocationAlgorithm::kSga, AllocationAlgorithm::kCbba, AllocationAlgorithm::kAcbba}) {
    LossyMediumOptions lo;
    lo.loss_probability = 0.2;
    lo.max_delay_steps = 3;
    lo.seed = 4;
    LossyMedium medium(s.num_agents(), lo);
    RunOptions o;
    o.algorithm = algorithm;
    o.acbba_refresh_period_steps = 5;
    const RunResult r = run_allocation(s, medium, o);
    std::string paths;
    for (size_t a = 0; a < r.bundles.size(); ++a) {
      if (a > 0) paths += ";";
      for (size_t i = 0; i < r.bundles[a].path.size(); ++i)
        paths += (i > 0 ? "," : "") + std::to_string(r.bundles[a].path[i]);
    }
    EXPECT_EQ(fnv1a64(paths), "7fe2d893544d7570") << to_string(algorithm) << ": " << paths;
    EXPECT_NEAR(r.quality.total_reward, 6.473516063611807, 1e-12) << to_string(algorithm);
  }
}

}  // namespace
}  // namespace tacc::channel
