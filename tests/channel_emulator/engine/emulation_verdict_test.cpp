// Runs that fail in ways the summary used to keep quiet about (issue 11), reproduced on the frame
// engine with hosts that misbehave as the real ones did: each must now carry its verdict.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <thread>

#include "agent/allocation/bid_message.hpp"
#include "agent/gate/gate_policy.hpp"
#include "agent/scenario/scenario.hpp"
#include "channel_emulator/engine/emulation.hpp"
#include "channel_emulator/record/run_output.hpp"

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::channel {
namespace {

namespace fs = std::filesystem;

agent::Scenario sar() {
  auto file = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) +
                                        "/launch/scenarios/sar_10uav_20tasks.json");
  EXPECT_TRUE(file.ok());
  return *agent::resolve_scenario(*file, 1);
}

std::vector<int> range(int from, int to) {
  std::vector<int> ids;
  for (int i = from; i < to; ++i) ids.push_back(i);
  return ids;
}

std::string reasons(const idl::RunSummary& s) {
  std::string out;
  for (const auto& r : s.invalid_reasons()) out += r + "\n";
  return out;
}

// A virtual host whose nodes in `liars` answer every frame with a bid that is not a finite number
// (what a base_reward of 1e308 did: the bids overflow the wire's 32-bit floats).
class NonFiniteBids : public NodeHost {
 public:
  NonFiniteBids(const agent::Scenario& s, std::vector<int> nodes, std::set<int> liars)
      : inner_(s, nodes, s.seed), ids_(std::move(nodes)), liars_(std::move(liars)) {}
  const std::vector<int>& nodes() const override { return ids_; }
  void send(int frame, const std::vector<Downlink>& d) override { inner_.send(frame, d); }
  void collect(int frame, CollectResult& r) override {
    inner_.collect(frame, r);
    for (int node : liars_) {
      auto& u = r.uplinks[node];
      agent::BidMessage m;
      m.sender = node;
      m.entries.push_back({0, node, std::numeric_limits<float>::infinity(), 1});
      u->transmit = true;
      u->message = agent::encode(m);
    }
  }

 private:
  VirtualHost inner_;
  std::vector<int> ids_;
  std::set<int> liars_;
};

// Nodes that never joined the episode (DDS nodes that did not connect): absent, and silent.
class AbsentNodes : public NodeHost {
 public:
  explicit AbsentNodes(std::vector<int> nodes) : ids_(std::move(nodes)) {}
  const std::vector<int>& nodes() const override { return ids_; }
  void send(int, const std::vector<Downlink>&) override {}
  void collect(int, CollectResult&) override {}
  std::vector<int> absent() const override { return ids_; }

 private:
  std::vector<int> ids_;
};

// What SIGTERM to tacc_launch did: the agents stop answering during the frame in which the
// channel is told to stop.
class StoppedMidFrame : public NodeHost {
 public:
  StoppedMidFrame(const agent::Scenario& s, std::vector<int> nodes, int frame,
                  std::atomic<bool>* stop)
      : inner_(s, nodes, s.seed), ids_(std::move(nodes)), frame_(frame), stop_(stop) {}
  const std::vector<int>& nodes() const override { return ids_; }
  void send(int frame, const std::vector<Downlink>& d) override { inner_.send(frame, d); }
  void collect(int frame, CollectResult& r) override {
    if (frame >= frame_) {
      *stop_ = true;  // the signal reaches the channel while its nodes are gone
      return;
    }
    inner_.collect(frame, r);
  }

 private:
  VirtualHost inner_;
  std::vector<int> ids_;
  int frame_;
  std::atomic<bool>* stop_;
};

// A host starved of the CPU once: at `frame` it answers `delay` late (a loaded machine).
class StalledOnce : public NodeHost {
 public:
  StalledOnce(const agent::Scenario& s, std::vector<int> nodes, int frame,
              std::chrono::milliseconds delay)
      : inner_(s, nodes, s.seed), ids_(std::move(nodes)), frame_(frame), delay_(delay) {}
  const std::vector<int>& nodes() const override { return ids_; }
  void send(int frame, const std::vector<Downlink>& d) override { inner_.send(frame, d); }
  void collect(int frame, CollectResult& r) override {
    if (frame == frame_) std::this_thread::sleep_for(delay_);
    inner_.collect(frame, r);
  }

 private:
  VirtualHost inner_;
  std::vector<int> ids_;
  int frame_;
  std::chrono::milliseconds delay_;
};

class EmulationVerdict : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tacc_verdict_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result<idl::RunSummary> run(std::vector<std::unique_ptr<NodeHost>> hosts, EmulationOptions o,
                              const std::atomic<bool>* stop = nullptr) {
    o.out = dir_ / "run";
    o.seed = s_.seed;
    o.quiet = true;
    const std::vector<agent::NodeKind> kinds(s_.num_agents(), agent::NodeKind::kVirtual);
    return run_emulation(s_, o, kinds, std::move(hosts), stop);
  }
  // The replay of the run's record judges it alike.
  void expect_replay_agrees(const idl::RunSummary& live_summary) {
    auto replayed = replay_record(dir_ / "run" / "record.pb", dir_ / "replay");
    ASSERT_TRUE(replayed.ok()) << replayed.error().message;
    idl::RunSummary live = live_summary;
    live.clear_wall_time_s();
    live.mutable_realtime()->clear_wall_time_s();
    live.mutable_realtime()->clear_scale();
    EXPECT_EQ(live.SerializeAsString(), replayed->SerializeAsString());
  }

  agent::Scenario s_ = sar();
  fs::path dir_;
};

TEST_F(EmulationVerdict, AHealthyRunIsValidAndSaysWhatMadeIt) {
  std::vector<std::unique_ptr<NodeHost>> hosts;
  hosts.push_back(std::make_unique<VirtualHost>(s_, range(0, 10), s_.seed));
  EmulationOptions o;
  o.provenance.set_tool("tacc_channel");
  o.provenance.set_command_line("tacc_channel --nodes virtual");
  o.provenance.set_gate("always");
  auto s = run(std::move(hosts), o);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_TRUE(s->valid()) << reasons(*s);
  EXPECT_FALSE(s->failed());
  EXPECT_FALSE(s->interrupted());
  EXPECT_EQ(s->algorithm(), "acbba");
  EXPECT_EQ(s->channel().expected_uplinks(), 10 * 136);
  EXPECT_EQ(s->provenance().command_line(), "tacc_channel --nodes virtual");
  EXPECT_EQ(s->provenance().seed(), s_.seed);
  EXPECT_EQ(s->provenance().scenario_digest(),
            agent::fnv1a_hex(agent::to_proto(s_).SerializeAsString()));
  EXPECT_EQ(s->verdict_bounds().max_missing_share(), 0.05);
  for (const auto& n : s->nodes()) EXPECT_TRUE(n.connected());
  expect_replay_agrees(*s);
}

TEST_F(EmulationVerdict, TheAlgorithmIsTheGateThatRan) {
  EXPECT_EQ(RunAccumulator::algorithm_of_gate(""), "acbba");
  EXPECT_EQ(RunAccumulator::algorithm_of_gate("always"), "acbba");
  EXPECT_EQ(RunAccumulator::algorithm_of_gate("full"), "acbba+full");
  EXPECT_EQ(RunAccumulator::algorithm_of_gate("acbba"), "acbba+full");  // --gate acbba, the same
  EXPECT_EQ(RunAccumulator::algorithm_of_gate("event"), "acbba+event");
  EXPECT_EQ(RunAccumulator::algorithm_of_gate("random:0.5"), "acbba+random:0.5");
  EXPECT_EQ(RunAccumulator::algorithm_of_gate("policy:/p/sar.pb"), "tacc");
  agent::GateOptions event;
  event.kind = agent::GateKind::kEvent;
  std::vector<std::unique_ptr<NodeHost>> hosts;
  hosts.push_back(std::make_unique<VirtualHost>(s_, range(0, 10), s_.seed, event));
  EmulationOptions o;
  o.frames = 20;
  o.provenance.set_gate("event");
  auto s = run(std::move(hosts), o);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->algorithm(), "acbba+event");
}

// Issue 11: "base_reward 1e308 passes validation, every node is then dropped ('non-finite bid'),
// exit 0, 'conflict-free yes', 20 of 20 unassigned."
TEST_F(EmulationVerdict, NodesDroppedForNonFiniteBidsFailTheRunAndSayWhy) {
  std::vector<std::unique_ptr<NodeHost>> hosts;
  hosts.push_back(std::make_unique<NonFiniteBids>(s_, range(0, 10),
                                                  std::set<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  auto s = run(std::move(hosts), {});
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->lost_nodes_size(), 10);
  EXPECT_FALSE(s->valid());
  EXPECT_TRUE(s->failed());
  EXPECT_NE(reasons(*s).find("every node was lost (10 of 10)"), std::string::npos) << reasons(*s);
  EXPECT_NE(reasons(*s).find("nodes 0-9 sent non-finite bids"), std::string::npos) << reasons(*s);
  EXPECT_NE(s->nodes(4).down_reason().find("uplinks refused: "), std::string::npos);
  EXPECT_NE(s->nodes(4).down_reason().find("non-finite bid"), std::string::npos)
      << s->nodes(4).down_reason();
  EXPECT_EQ(s->nodes(4).rejected_uplinks(), 1);
  EXPECT_EQ(s->channel().rejected_uplinks(), 10);
  expect_replay_agrees(*s);
}

TEST_F(EmulationVerdict, OneNodeWithNonFiniteBidsMakesTheRunInvalid) {
  std::vector<std::unique_ptr<NodeHost>> hosts;
  hosts.push_back(std::make_unique<NonFiniteBids>(s_, range(0, 10), std::set<int>{6}));
  auto s = run(std::move(hosts), {});
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(s->valid());
  EXPECT_FALSE(s->failed());
  EXPECT_NE(reasons(*s).find("node 6 sent non-finite bids"), std::string::npos) << reasons(*s);
  EXPECT_NE(reasons(*s).find("1 of 10 node lost during the run: 6 at frame 1 (uplinks refused"),
            std::string::npos)
      << reasons(*s);
}

// Issue 11: "tacc_channel with no agent started: exit 0, converged: true, 10 of 10 nodes lost".
TEST_F(EmulationVerdict, NoNodeConnectedFailsTheRun) {
  std::vector<std::unique_ptr<NodeHost>> hosts;
  hosts.push_back(std::make_unique<AbsentNodes>(range(0, 10)));
  auto s = run(std::move(hosts), {});
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->failed());
  EXPECT_EQ(s->never_connected_size(), 10);
  ASSERT_EQ(s->invalid_reasons_size(), 1) << reasons(*s);
  EXPECT_EQ(s->invalid_reasons(0), "no node ever connected (10 of 10): nothing ran");
  EXPECT_EQ(s->nodes(0).down_reason(), "never connected");
  EXPECT_FALSE(s->nodes(0).connected());
  expect_replay_agrees(*s);
}

TEST_F(EmulationVerdict, SomeNodesThatNeverConnectedAreNamed) {
  std::vector<std::unique_ptr<NodeHost>> hosts;
  hosts.push_back(std::make_unique<AbsentNodes>(std::vector<int>{3, 8}));
  std::vector<int> rest = range(0, 10);
  rest.erase(std::remove_if(rest.begin(), rest.end(), [](int a) { return a == 3 || a == 8; }),
             rest.end());
  hosts.push_back(std::make_unique<VirtualHost>(s_, rest, s_.seed));
  auto s = run(std::move(hosts), {});
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(s->valid());
  EXPECT_FALSE(s->failed());
  EXPECT_EQ(reasons(*s), "nodes 3, 8 never connected (2 of 10)\n");
}

// Issue 11: "After SIGTERM/SIGINT to tacc_launch, summary.json lists healthy agents as lost."
TEST_F(EmulationVerdict, AnInterruptionMarksNoHealthyNodeLost) {
  std::atomic<bool> stop{false};
  std::vector<std::unique_ptr<NodeHost>> hosts;
  hosts.push_back(std::make_unique<StoppedMidFrame>(s_, range(0, 4), 40, &stop));
  hosts.push_back(std::make_unique<VirtualHost>(s_, range(4, 10), s_.seed));
  auto s = run(std::move(hosts), {}, &stop);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->steps_run(), 39);  // frame 40, during which the nodes went, is not recorded
  EXPECT_EQ(s->lost_nodes_size(), 0);
  for (const auto& n : s->nodes()) EXPECT_EQ(n.status(), "ok") << n.node();
  EXPECT_TRUE(s->interrupted());
  EXPECT_FALSE(s->failed());
  EXPECT_EQ(reasons(*s), "interrupted after 39 of 136 frames\n");
  expect_replay_agrees(*s);
}

// Issue 11: realtime runs on a loaded host that lagged and reported success.
TEST_F(EmulationVerdict, ARealtimeRunThatFallsBehindIsNotAResult) {
  std::vector<std::unique_ptr<NodeHost>> hosts;
  hosts.push_back(
      std::make_unique<StalledOnce>(s_, range(0, 10), 5, std::chrono::milliseconds(400)));
  EmulationOptions o;
  o.clock = ClockMode::kRealtime;
  o.realtime_scale = 4;
  o.frames = 40;
  auto s = run(std::move(hosts), o);
  ASSERT_TRUE(s.ok());
  EXPECT_GT(s->realtime().max_lag_s(), 0.3);
  EXPECT_NEAR(s->realtime().max_lag_bound_s(), 5 * s_.channel.frame_duration_s() / 4, 1e-12);
  EXPECT_FALSE(s->valid());
  EXPECT_TRUE(s->failed());
  EXPECT_NE(reasons(*s).find("the realtime clock fell "), std::string::npos) << reasons(*s);
  EXPECT_NE(reasons(*s).find("not a result"), std::string::npos) << reasons(*s);
  expect_replay_agrees(*s);
}

}  // namespace
}  // namespace tacc::channel
