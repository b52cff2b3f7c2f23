#include "channel_emulator/engine/frame_engine.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <sstream>

#include "agent/scenario/scenario.hpp"
#include "channel_emulator/engine/emulation.hpp"
#include "channel_emulator/record/run_output.hpp"

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::channel {
namespace {

namespace fs = std::filesystem;

agent::Scenario sar(uint64_t seed = 1) {
  auto file = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) +
                                        "/launch/scenarios/sar_10uav_20tasks.json");
  EXPECT_TRUE(file.ok());
  return *agent::resolve_scenario(*file, seed);
}

std::vector<idl::FrameRecord> run_frames(const agent::Scenario& s,
                                         std::vector<std::unique_ptr<NodeHost>> hosts, int frames) {
  EngineOptions o;
  o.seed = s.seed;
  o.frames = frames;
  FrameEngine e(s, o, std::move(hosts));
  std::vector<idl::FrameRecord> out;
  while (!e.done()) out.push_back(e.step());
  return out;
}

std::vector<int> all_nodes(const agent::Scenario& s) {
  std::vector<int> ids(s.num_agents());
  for (int i = 0; i < s.num_agents(); ++i) ids[i] = i;
  return ids;
}

TEST(FrameEngine, SplittingNodesOverHostsChangesNothing) {
  const auto s = sar();
  std::vector<std::unique_ptr<NodeHost>> one, two;
  one.push_back(std::make_unique<VirtualHost>(s, all_nodes(s), s.seed));
  two.push_back(std::make_unique<VirtualHost>(s, std::vector<int>{1, 3, 5, 7, 9}, s.seed));
  two.push_back(std::make_unique<VirtualHost>(s, std::vector<int>{0, 2, 4, 6, 8}, s.seed));
  const auto a = run_frames(s, std::move(one), 60);
  const auto b = run_frames(s, std::move(two), 60);
  ASSERT_EQ(a.size(), b.size());
  for (size_t f = 0; f < a.size(); ++f)
    EXPECT_EQ(a[f].SerializeAsString(), b[f].SerializeAsString()) << f;
}

// The emulation loop keeps one record for every frame: a record filled over the previous
// frame's (its repeated fields reused) is the fresh record of that frame, byte for byte.
TEST(FrameEngine, AReusedRecordIsTheFreshRecordOfItsFrame) {
  const auto s = sar();
  std::vector<std::unique_ptr<NodeHost>> hosts;
  hosts.push_back(std::make_unique<VirtualHost>(s, all_nodes(s), s.seed));
  const auto fresh = run_frames(s, std::move(hosts), 120);
  hosts.clear();
  hosts.push_back(std::make_unique<VirtualHost>(s, all_nodes(s), s.seed));
  EngineOptions o;
  o.seed = s.seed;
  o.frames = 120;
  FrameEngine e(s, o, std::move(hosts));
  idl::FrameRecord reused;
  int deliveries = 0;
  for (const auto& f : fresh) {
    e.step(&reused);
    deliveries += reused.deliveries_size();
    EXPECT_EQ(reused.SerializeAsString(), f.SerializeAsString()) << f.frame();
  }
  EXPECT_GT(deliveries, 0);  // frames with and without traffic alternate in the run
}

// Wraps a virtual host and corrupts what some nodes answer.
class HostileHost : public NodeHost {
 public:
  HostileHost(const agent::Scenario& s, std::vector<int> nodes)
      : inner_(s, nodes, s.seed), ids_(nodes) {}
  const std::vector<int>& nodes() const override { return ids_; }
  void send(int frame, const std::vector<Downlink>& d) override { inner_.send(frame, d); }
  void collect(int frame, CollectResult& r) override {
    inner_.collect(frame, r);
    auto& u = r.uplinks[ids_[0]];
    if (frame == 5) u->frame = 99;         // wrong frame
    if (frame == 6) u->bundle = {0, 0};    // duplicate task
    if (frame == 7) u->path = {19, 7, 3};  // path not the bundle
    if (frame == 8) {                      // undecodable payload
      u->transmit = true;
      u->message = {0x7A, 1, 0, 0};
    }
    if (frame == 9) u->bundle = u->path = {4000};  // task out of range
  }

 private:
  VirtualHost inner_;
  std::vector<int> ids_;
};

TEST(FrameEngine, MalformedUplinksAreDroppedCountedAndTouchNobodyElse) {
  const auto s = sar();
  std::vector<std::unique_ptr<NodeHost>> hosts;
  hosts.push_back(std::make_unique<HostileHost>(s, std::vector<int>{0}));
  std::vector<int> rest;
  for (int i = 1; i < s.num_agents(); ++i) rest.push_back(i);
  hosts.push_back(std::make_unique<VirtualHost>(s, rest, s.seed));
  EngineOptions o;
  o.seed = s.seed;
  o.frames = 136;
  o.mark_down_on_first_miss = false;  // keep node 0 alive to see every case
  FrameEngine e(s, o, std::move(hosts));
  int invalid = 0;
  while (!e.done()) {
    const auto f = e.step();
    invalid += f.invalid_uplinks();
    if (f.frame() >= 5 && f.frame() <= 9) {
      EXPECT_EQ(f.invalid_uplinks(), 1u) << f.frame();
      ASSERT_EQ(f.missing_size(), 1) << f.frame();
      EXPECT_EQ(f.missing(0), 0u);
    }
  }
  EXPECT_EQ(invalid, 5);
  for (int i = 0; i < s.num_agents(); ++i) EXPECT_FALSE(e.is_down(i));
}

TEST(FrameEngine, ANodeMissingTheBarrierIsMarkedDownOnce) {
  const auto s = sar();
  class Silent : public NodeHost {
   public:
    const std::vector<int>& nodes() const override { return ids_; }
    void send(int, const std::vector<Downlink>&) override {}
    void collect(int, CollectResult&) override {}
    std::vector<int> ids_{0};
  };
  std::vector<std::unique_ptr<NodeHost>> hosts;
  hosts.push_back(std::make_unique<Silent>());
  std::vector<int> rest;
  for (int i = 1; i < s.num_agents(); ++i) rest.push_back(i);
  hosts.push_back(std::make_unique<VirtualHost>(s, rest, s.seed));
  const auto frames = run_frames(s, std::move(hosts), 10);
  ASSERT_EQ(frames[0].went_down_size(), 1);
  EXPECT_EQ(frames[0].went_down(0), 0u);
  for (size_t f = 1; f < frames.size(); ++f) EXPECT_EQ(frames[f].went_down_size(), 0);
  for (const auto& f : frames)
    for (const auto& d : f.deliveries())
      EXPECT_NE(d.receiver(), 0u);  // nothing goes to a dead node
}

// Wraps a virtual host and keeps the feedback every downlink carried.
class FeedbackRecorder : public NodeHost {
 public:
  FeedbackRecorder(const agent::Scenario& s, std::vector<int> nodes)
      : inner_(s, nodes, s.seed), ids_(std::move(nodes)) {}
  const std::vector<int>& nodes() const override { return ids_; }
  void send(int frame, const std::vector<Downlink>& d) override {
    for (int node : ids_) seen[frame].push_back(d[node].feedback.reception_share);
    inner_.send(frame, d);
  }
  void collect(int frame, CollectResult& r) override { inner_.collect(frame, r); }
  std::map<int, std::vector<double>> seen;  // frame -> reception share per node

 private:
  VirtualHost inner_;
  std::vector<int> ids_;
};

// The reception share of each node's feedback, recomputed from the frame records alone: of the
// grants to the agents a node received from in the last 20 frames, the share it received,
// averaged with weight 0.9 per frame, rounded to float; 1 before any such grant.
TEST(FrameEngine, TheReceptionShareIsWhatTheRecordSaysEachNodeReceivedOfItsNeighbours) {
  const auto s = sar();
  const int n = s.num_agents();
  auto host = std::make_unique<FeedbackRecorder>(s, all_nodes(s));
  FeedbackRecorder* rec = host.get();
  std::vector<std::unique_ptr<NodeHost>> hosts;
  hosts.push_back(std::move(host));
  EngineOptions o;
  o.seed = s.seed;
  o.frames = 200;
  FrameEngine e(s, o, std::move(hosts));  // owns the recorder
  std::vector<idl::FrameRecord> frames;
  while (!e.done()) frames.push_back(e.step());
  std::vector<int> heard(static_cast<size_t>(n) * n, 0);
  std::vector<double> grants(n, 0.0), received(n, 0.0), share(n, 1.0);
  int losses = 0, below_one = 0;
  for (const auto& f : frames) {
    const int frame = static_cast<int>(f.frame());
    ASSERT_EQ(rec->seen[frame], share) << "frame " << frame;  // what frame - 1 left
    losses += f.link_losses();
    std::vector<int> g_now(n, 0), r_now(n, 0);
    for (const auto& g : f.grants()) {
      const int src = static_cast<int>(g.sender());
      for (int r = 0; r < n; ++r) {
        if (r == src) continue;
        int& h = heard[static_cast<size_t>(r) * n + src];
        const bool neighbour = h > 0 && frame - h <= 20;
        g_now[r] += neighbour;
        bool got = false;
        for (const auto& d : f.deliveries())
          got |= static_cast<int>(d.source()) == src && static_cast<int>(d.receiver()) == r &&
                 d.slot() == g.first_slot();
        if (!got) continue;
        r_now[r] += neighbour;
        h = frame;
      }
    }
    for (int r = 0; r < n; ++r) {
      grants[r] = 0.9 * grants[r] + g_now[r];
      received[r] = 0.9 * received[r] + r_now[r];
      if (grants[r] > 0.0) share[r] = static_cast<float>(std::min(1.0, received[r] / grants[r]));
      below_one += share[r] < 1.0;
    }
  }
  // The run lost messages, and the shares said so.
  EXPECT_GT(losses, 0);
  EXPECT_GT(below_one, 0);
}

TEST(Emulation, VirtualRunOnSarConvergesAndReplayReproducesIt) {
  const auto s = sar();
  const fs::path dir =
      fs::temp_directory_path() / ("tacc_engine_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  EmulationOptions o;
  o.out = dir / "run";
  o.seed = s.seed;
  o.quiet = true;
  std::vector<std::unique_ptr<NodeHost>> hosts;
  hosts.push_back(std::make_unique<VirtualHost>(s, all_nodes(s), s.seed));
  auto kinds = std::vector<agent::NodeKind>(s.num_agents(), agent::NodeKind::kVirtual);
  auto summary = run_emulation(s, o, kinds, std::move(hosts));
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_TRUE(summary->converged());
  EXPECT_EQ(summary->metrics().conflict_ratio(), 0.0);
  EXPECT_EQ(summary->steps_run(), 136);
  auto replay = replay_record(dir / "run" / "record.pb", dir / "replay");
  ASSERT_TRUE(replay.ok()) << replay.error().message;
  idl::RunSummary live = *summary;
  live.clear_wall_time_s();
  live.mutable_realtime()->clear_wall_time_s();
  live.mutable_realtime()->clear_scale();
  EXPECT_EQ(live.SerializeAsString(), replay->SerializeAsString());
  auto read = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(read(dir / "run" / "frames.csv"), read(dir / "replay" / "frames.csv"));

  // The summary's peak slots and eq. 20 are those of frames.csv: the most slots in one frame
  // (column 7), and the bytes (column 5) over the episode's frames.
  int peak = 0;
  int64_t bytes = 0;
  std::istringstream csv(read(dir / "run" / "frames.csv"));
  std::string line;
  std::getline(csv, line);  // header
  while (std::getline(csv, line)) {
    std::vector<std::string> col;
    std::istringstream row(line);
    for (std::string c; std::getline(row, c, ',');) col.push_back(c);
    bytes += std::stoll(col[4]);
    peak = std::max(peak, std::stoi(col[6]));
  }
  EXPECT_GT(peak, 0);
  EXPECT_EQ(summary->metrics().peak_slots_per_step(), peak);
  EXPECT_EQ(summary->metrics().total_bytes(), bytes);
  EXPECT_DOUBLE_EQ(summary->metrics().overhead_bytes_per_step(), bytes / 136.0);

  // A corrupt record is refused with the reason, and nothing is written over good files.
  std::string rec = read(dir / "run" / "record.pb");
  rec.resize(rec.size() / 2);
  std::ofstream(dir / "broken.pb", std::ios::binary) << rec;
  auto bad = replay_record(dir / "broken.pb", dir / "replay2");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("corrupt frame record"), std::string::npos)
      << bad.error().message;
  EXPECT_FALSE(fs::exists(dir / "replay2" / "summary.json"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tacc::channel

namespace tacc::channel {
namespace {

// The training scenario is chosen so that the TDMA channel is the bottleneck under
// always-transmit (every agent sends all it knows every round): the frames fill up and messages
// queue and drop; with the protocol's own event-driven traffic they do not.
TEST(SwarmScenario, TheChannelIsTheBottleneckUnderAlwaysTransmit) {
  auto file = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) +
                                        "/launch/scenarios/swarm_30uav.json");
  ASSERT_TRUE(file.ok());
  const auto s = *agent::resolve_scenario(*file, 3);
  auto occupancy = [&](agent::GateKind kind, int* drops) {
    agent::GateOptions gate;
    gate.kind = kind;
    std::vector<std::unique_ptr<NodeHost>> hosts;
    hosts.push_back(std::make_unique<VirtualHost>(s, all_nodes(s), s.seed, gate));
    const auto frames = run_frames(s, std::move(hosts), 200);
    double slots = 0;
    *drops = 0;
    for (const auto& f : frames) {
      for (const auto& g : f.grants()) slots += g.num_slots();
      *drops += static_cast<int>(f.queue_drops());
    }
    return slots / (200.0 * s.channel.slots_per_frame);
  };
  int full_drops = 0, own_drops = 0;
  EXPECT_GT(occupancy(agent::GateKind::kFull, &full_drops), 0.85);
  EXPECT_GT(full_drops, 100);
  EXPECT_LT(occupancy(agent::GateKind::kAlways, &own_drops), 0.5);
  EXPECT_EQ(own_drops, 0);
}

}  // namespace
}  // namespace tacc::channel
