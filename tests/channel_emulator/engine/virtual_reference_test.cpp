// The virtual-node path's outputs pinned to a recorded reference: frames.csv and record.pb of
// fixed runs (several scenarios, a lossy channel, swarm_30uav with the protocol's own traffic and
// with the full resend of every round, a generated swarm of 60) hash to the digests recorded
// with the frame engine and virtual nodes before their speed work (commit 7d9dedf). Any change
// to what a virtual run does or writes (an entry merged differently, a draw moved, a field
// encoded otherwise) changes a digest. To re-record after an intended protocol change, run with
// TACC_PRINT_DIGESTS=1 and copy the printed lines.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "agent/gate/gate.hpp"
#include "agent/scenario/scenario.hpp"
#include "agent/scenario/scenario_generator.hpp"
#include "channel_emulator/engine/emulation.hpp"
#include "channel_emulator/record/record_format.hpp"

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::channel {
namespace {

agent::Scenario from_file(const std::string& name, uint64_t seed) {
  auto file = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) + "/launch/scenarios/" + name);
  EXPECT_TRUE(file.ok());
  auto s = agent::resolve_scenario(*file, seed);
  EXPECT_TRUE(s.ok()) << s.error().message;
  return *s;
}

namespace fs = std::filesystem;

struct Digests {
  uint64_t csv = 0;
  uint64_t record = 0;
};

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The benchmark's kind of swarm: n agents, 2n tasks, positions drawn at random on a map whose
// area grows with n.
Result<agent::Scenario> generated(int n, uint64_t seed, int episode_frames) {
  agent::GeneratorOptions g;
  g.num_agents = n;
  g.num_tasks = 2 * n;
  g.side_m = 4000.0 * std::sqrt(n / 10.0);
  g.seed = seed;
  g.episode_frames = episode_frames;
  return agent::resolve_scenario(agent::generate_scenario(g), seed);
}

// One virtual run of `frames` frames (0: the episode) with `gate`; the digests of its files.
Digests run(const std::string& name, const agent::Scenario& s, int frames,
            const agent::GateOptions& g) {
  const fs::path dir =
      fs::temp_directory_path() / ("tacc_virtual_ref_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  EmulationOptions o;
  o.out = dir;
  o.seed = s.seed;
  o.frames = frames;
  o.quiet = true;
  std::vector<int> ids(s.num_agents());
  for (int a = 0; a < s.num_agents(); ++a) ids[a] = a;
  std::vector<std::unique_ptr<NodeHost>> hosts;
  hosts.push_back(std::make_unique<VirtualHost>(s, ids, s.seed, g));
  const std::vector<agent::NodeKind> kinds(s.num_agents(), agent::NodeKind::kVirtual);
  auto summary = run_emulation(s, o, kinds, std::move(hosts));
  EXPECT_TRUE(summary.ok()) << summary.error().message;
  Digests d{fnv1a64(read(dir / "frames.csv")), fnv1a64(read(dir / "record.pb"))};
  if (std::getenv("TACC_PRINT_DIGESTS"))
    std::printf("  %s: {0x%016llxULL, 0x%016llxULL}\n", name.c_str(),
                static_cast<unsigned long long>(d.csv), static_cast<unsigned long long>(d.record));
  fs::remove_all(dir);
  return d;
}

Digests run(const std::string& name, const agent::Scenario& s, int frames,
            agent::GateKind gate = agent::GateKind::kAlways, double probability = 1.0) {
  agent::GateOptions g;
  g.kind = gate;
  g.probability = probability;
  return run(name, s, frames, g);
}

// A policy gate: every node observes (the observation tracker) and samples or takes the more
// likely action.
agent::GateOptions policy_gate(const std::string& file, bool greedy) {
  auto g = agent::parse_gate("policy:" + std::string(TACC_SOURCE_DIR) + "/launch/policies/" + file);
  EXPECT_TRUE(g.ok()) << g.error().message;
  g->greedy = greedy;
  return *g;
}

void expect(const Digests& got, const Digests& want, const char* what) {
  EXPECT_EQ(got.csv, want.csv) << what << ": frames.csv differs from the reference";
  EXPECT_EQ(got.record, want.record) << what << ": record.pb differs from the reference";
}

TEST(VirtualReference, SarEpisode) {
  expect(run("sar", from_file("sar_10uav_20tasks.json", 1), 0),
         {0x515788aa42ac02a0ULL, 0xa6ba4965a7f8d1bdULL}, "sar_10uav_20tasks seed 1");
}

// Short range, strong shadowing and long outages: most decisions are losses, repairs ride on the
// staleness refresh.
TEST(VirtualReference, SarLossyChannel) {
  agent::Scenario s = from_file("sar_10uav_20tasks.json", 5);
  s.channel.shadowing_sigma_db = 12.0;
  s.channel.outage.p_good_to_bad = 0.05;
  s.channel.outage.p_bad_to_good = 0.1;
  s.channel.outage.bad_loss = 0.9;
  s.channel.range_m = 0.6 * s.channel.range_m;
  expect(run("sar_lossy", s, 1500), {0xee9c391918e5f078ULL, 0x5c62c2bae2ed62d0ULL},
         "lossy sar seed 5");
}

TEST(VirtualReference, Swarm30) {
  expect(run("swarm30", from_file("swarm_30uav.json", 3), 10000),
         {0x0d6e37c6a1366f24ULL, 0x5199d6f54b67b3d2ULL}, "swarm_30uav seed 3");
}

// Every round sends everything: the channel saturates, messages queue and drop.
TEST(VirtualReference, Swarm30FullResend) {
  expect(run("swarm30_full", from_file("swarm_30uav.json", 4), 400, agent::GateKind::kFull),
         {0xa1cf49d4ff664474ULL, 0x69d2e571d668fcafULL}, "swarm_30uav seed 4, full gate");
}

// The event gate, and a random gate that holds back half of the rounds' messages.
TEST(VirtualReference, Swarm30EventAndRandomGates) {
  expect(run("swarm30_event", from_file("swarm_30uav.json", 5), 1000, agent::GateKind::kEvent),
         {0xad66aa5d76191c73ULL, 0xd6a3b59b9a8bb779ULL}, "swarm_30uav seed 5, event gate");
  expect(
      run("swarm30_random", from_file("swarm_30uav.json", 6), 1000, agent::GateKind::kRandom, 0.5),
      {0x9ca4c499b229b780ULL, 0x23105ba47ed813cdULL}, "swarm_30uav seed 6, random:0.5 gate");
}

// The benchmark's kind of swarm: 60 agents, 120 tasks, positions drawn at random.
TEST(VirtualReference, Generated60) {
  auto s = generated(60, 7, 800);
  ASSERT_TRUE(s.ok()) << s.error().message;
  expect(run("generated60", *s, 0), {0xac5a36f9885ced7fULL, 0x71499c0f629d3d88ULL},
         "generated 60 agents seed 7");
}

// The policy gates (added later; digests recorded with c607e51, whose frames.csv for these runs
// hashes as 7d9dedf's tacc_channel's with the same scenario, seed, frames and gate, and whose
// record.pb frame entries equal that build's byte for byte):
// the general gate sampling on swarm_30uav, and greedy on a generated swarm of 100, past the
// observation tracker's 64-agent layout.
TEST(VirtualReference, Swarm30PolicyGateSampling) {
  expect(run("swarm30_policy", from_file("swarm_30uav.json", 8), 600,
             policy_gate("tacc_general2.pb", false)),
         {0x9366ed9bc6de04ceULL, 0x5192eda92035f0ddULL}, "swarm_30uav seed 8, tacc_general2 sampling");
}

TEST(VirtualReference, Generated100PolicyGateGreedy) {
  auto s = generated(100, 1, 200000);  // the benchmark's scenario of 100 nodes; 300 frames of it
  ASSERT_TRUE(s.ok()) << s.error().message;
  expect(run("generated100_policy", *s, 300, policy_gate("tacc_general2.pb", true)),
         {0x4080e65f1c4effceULL, 0xd47309643dc0b39fULL},
         "generated 100 agents seed 1, tacc_general2 greedy");
}

}  // namespace
}  // namespace tacc::channel
