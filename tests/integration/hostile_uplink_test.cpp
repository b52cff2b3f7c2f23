// A faulty or hostile DDS participant on a run's domain, publishing Uplinks that claim unknown
// nodes, future frames, other nodes' identities, undecodable or oversized payloads. The channel
// must drop and count them, keep waiting for the genuine uplinks, and produce the same episode
// as without the intruder.
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <sstream>
#include <thread>
#include <vector>

#include "agent/dds/contract.hpp"
#include "agent/dds/dds_participant.hpp"
#include "agent/dds/dds_wire.hpp"
#include "idl/dds/tacc_ddsPubSubTypes.h"
#include "idl/run_summary.pb.h"
#include "launch/process/processes.hpp"
#include "tests/integration/process_util.hpp"

namespace {

namespace fs = std::filesystem;
using namespace eprosima::fastdds::dds;
using tacc::testing::read_file;
using tacc::testing::run_command;

using tacc::testing::kBin;
using tacc::testing::kSar;

// frames.csv's invalid_uplinks column (the 12th).
constexpr int kInvalidColumn = 11;

// Every line of frames.csv split at its commas.
std::vector<std::vector<std::string>> csv_cells(const std::string& csv) {
  std::stringstream in(csv);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::stringstream cells(line);
    rows.emplace_back();
    for (std::string cell; std::getline(cells, cell, ',');) rows.back().push_back(cell);
  }
  return rows;
}

// frames.csv without the invalid_uplinks column.
std::string without_invalid_column(const std::string& csv) {
  std::string out;
  for (const auto& row : csv_cells(csv)) {
    for (size_t col = 0; col < row.size(); ++col)
      if (col != kInvalidColumn) out += row[col] + ',';
    out += '\n';
  }
  return out;
}

// The sum of frames.csv's invalid_uplinks column over the frames (its header skipped).
int64_t invalid_column_sum(const std::string& csv) {
  const auto rows = csv_cells(csv);
  int64_t sum = 0;
  for (size_t r = 1; r < rows.size(); ++r)
    if (rows[r].size() > kInvalidColumn) sum += std::stoll(rows[r][kInvalidColumn]);
  return sum;
}

TEST(HostileUplinks, AreDroppedCountedAndChangeNothingElse) {
  tacc::launch::DomainLock held;  // a domain no run uses meanwhile (tacc_launch's lock)
  ASSERT_TRUE(held.acquire(-1));
  const int domain = held.domain();
  const fs::path dir =
      fs::temp_directory_path() / ("tacc_hostile_test_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const uint64_t run_id = 4242;

  tacc::agent::DdsConfig config;  // a client of the run's discovery server, the channel
  config.domain = domain;
  auto p = tacc::agent::DdsParticipant::create(config, "hostile");
  ASSERT_TRUE(p.ok()) << p.error().message;
  auto up_t =
      (*p)->topic(tacc::agent::kUplinkTopic, TypeSupport(new tacc::dds::UplinkPubSubType()));
  auto down_t =
      (*p)->topic(tacc::agent::downlink_topic(1), TypeSupport(new tacc::dds::DownlinkPubSubType()));
  ASSERT_TRUE(up_t.ok() && down_t.ok());
  // In node 0's partition (without DDS Security anyone may publish there); the samples claiming
  // node 1 are refused for their writer's partition.
  auto writer =
      (*p)->writer(*up_t, tacc::agent::kFrameWriterProfile, tacc::agent::node_partition(0));
  auto spy = (*p)->reader(*down_t, tacc::agent::kFrameReaderProfile);  // learns the current frame
  ASSERT_TRUE(writer.ok() && spy.ok());

  std::atomic<bool> done{false};
  std::atomic<int> sent{0};
  std::thread intruder([&] {
    tacc::dds::Uplink u;
    tacc::dds::Downlink d;
    uint32_t frame = 1;
    int kind = 0;
    while (!done) {
      SampleInfo info;
      while ((*spy)->take_next_sample(&d, &info) ==
             eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
        if (info.valid_data) frame = d.frame();
      u = tacc::dds::Uplink();
      u.run_id(run_id);
      u.frame(frame);
      switch (kind++ % 4) {
        case 0: u.node(99); break;  // a node that does not exist
        case 1:
          u.node(0);
          u.frame(1'000'000);
          break;  // a frame not sent yet
        case 2:   // node 1's identity, garbage payload
          u.node(1);
          u.transmit(true);
          u.message() = {0x7A, 1, 1, 0, 1, 0, 0xFF};
          break;
        default:  // node 0's identity, 12 KB message
          u.node(0);
          u.transmit(true);
          u.message().assign(12000, 0x55);
          break;
      }
      if ((*writer)->write(&u)) ++sent;
      // One forgery every 3 ms: a node's reader history (depth 64) cannot fill with forgeries
      // unless the channel stalls for longer than a second; a flood that fast would evict genuine
      // samples (a documented limit without DDS Security).
      std::this_thread::sleep_for(std::chrono::milliseconds(3));
    }
  });

  tacc::testing::ProcessRun channel{};
  std::thread tc([&] {
    channel = run_command({kBin + "/tacc_channel", "--scenario", kSar, "--nodes", "mixed:2",
                           "--frames", "800", "--barrier-timeout-ms", "10000", "--quiet",
                           "--domain", std::to_string(domain), "--run-id", std::to_string(run_id),
                           "--out", (dir / "run").string()});
  });
  std::vector<std::thread> agents;
  std::vector<tacc::testing::ProcessRun> agent_runs(2);
  for (int a = 0; a < 2; ++a)
    agents.emplace_back([&, a] {
      agent_runs[a] = run_command({kBin + "/tacc_agent", "--quiet", "--node", std::to_string(a),
                                   "--scenario", kSar, "--domain", std::to_string(domain),
                                   "--run-id", std::to_string(run_id)});
    });
  tc.join();
  for (auto& t : agents) t.join();
  done = true;
  intruder.join();
  ASSERT_EQ(channel.exit_code, 0) << channel.output;
  for (const auto& r : agent_runs) EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_GT(sent.load(), 50);
  // The forged identities are refused by writer pinning or the writer's partition (logged with
  // the reason).
  EXPECT_NE(channel.output.find("claiming node 1: sent by another DDS writer"), std::string::npos)
      << channel.output;
  EXPECT_NE(channel.output.find("claiming node 0: sent by another DDS writer"), std::string::npos)
      << channel.output;

  tacc::idl::RunSummary s;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(read_file(dir / "run" / "summary.json"), &s)
          .ok());
  // How many forgeries land inside the episode depends on how fast the 800 frames run (one
  // every 3 ms of wall time: 9-50 seen, fewer the faster the emulator), so only "some" is
  // asserted; every one that landed is counted, frame by frame in frames.csv's invalid_uplinks
  // column and in the summary alike (the identity checks above name the refusals).
  EXPECT_GT(s.channel().invalid_uplinks(), 0);
  EXPECT_EQ(invalid_column_sum(read_file(dir / "run" / "frames.csv")),
            static_cast<int64_t>(s.channel().invalid_uplinks()));
  EXPECT_EQ(s.lost_nodes_size(), 0);
  EXPECT_EQ(s.channel().missing_uplinks(), 0);
  EXPECT_EQ(s.channel().late_uplinks(),
            0);  // forged old frames are invalid, not the node's lateness
  EXPECT_TRUE(s.converged());

  auto ref = run_command({kBin + "/tacc_channel", "--scenario", kSar, "--nodes", "virtual",
                          "--frames", "800", "--quiet", "--out", (dir / "reference").string()});
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  EXPECT_EQ(without_invalid_column(read_file(dir / "run" / "frames.csv")),
            without_invalid_column(read_file(dir / "reference" / "frames.csv")));
  fs::remove_all(dir);
}

// Heartbeats for node 0 from another writer on the run's domain (another run's: an agent of a
// run that ended, or that waits for its own channel, writes the same instance), written all
// through start-up. The channel keeps one heartbeat per node and took it every 10 ms: with a
// history of one, the foreign sample took the place of node 0's hello or ready before the
// channel took it, and node 0 "never connected" (a CI failure, reproduced with a stale agent of
// another run in 1 of 6 launches). Every node must start, and the episode be the virtual one.
TEST(HostileHeartbeats, ANodeStartsWhileAnotherRunWritesItsHeartbeats) {
  tacc::launch::DomainLock held;  // a domain no run uses meanwhile (tacc_launch's lock)
  ASSERT_TRUE(held.acquire(-1));
  const int domain = held.domain();
  const fs::path dir =
      fs::temp_directory_path() / ("tacc_hostile_hb_test_" + std::to_string(getpid()));
  fs::remove_all(dir);
  tacc::agent::DdsConfig config;
  config.domain = domain;
  auto p = tacc::agent::DdsParticipant::create(config, "another_run");
  ASSERT_TRUE(p.ok()) << p.error().message;
  auto hb_t = (*p)->topic(tacc::agent::kHeartbeatTopic,
                          TypeSupport(new tacc::dds::HeartbeatPubSubType()));
  ASSERT_TRUE(hb_t.ok());
  auto writer =
      (*p)->writer(*hb_t, tacc::agent::kStateWriterProfile, tacc::agent::node_partition(0));
  ASSERT_TRUE(writer.ok());
  std::atomic<bool> done{false};
  std::thread other_run([&] {
    tacc::dds::Heartbeat hb;
    hb.node(0);
    hb.run_id(999);  // not the run's
    for (int i = 0; !done; ++i) {
      hb.state(i % 2 ? tacc::agent::kHeartbeatReady : tacc::agent::kHeartbeatConnected);
      (*writer)->write(&hb);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  const std::string d = std::to_string(domain);
  tacc::testing::ProcessRun channel{}, agent{};
  std::thread tc([&] {
    channel = run_command({kBin + "/tacc_channel", "--scenario", kSar, "--nodes", "mixed:1",
                           "--quiet", "--seed", "2", "--domain", d, "--run-id", "4243",
                           "--discovery-timeout-s", "5", "--out", (dir / "run").string()});
  });
  std::thread ta([&] {
    agent = run_command({kBin + "/tacc_agent", "--quiet", "--node", "0", "--scenario", kSar,
                         "--domain", d, "--run-id", "4243"});
  });
  tc.join();
  ta.join();
  done = true;
  other_run.join();
  EXPECT_EQ(channel.exit_code, 0) << channel.output;
  EXPECT_EQ(agent.exit_code, 0) << agent.output;
  EXPECT_EQ(channel.output.find("never connected"), std::string::npos) << channel.output;
  auto ref = run_command({kBin + "/tacc_channel", "--scenario", kSar, "--nodes", "virtual",
                          "--seed", "2", "--quiet", "--out", (dir / "reference").string()});
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  EXPECT_EQ(read_file(dir / "run" / "frames.csv"), read_file(dir / "reference" / "frames.csv"));
  fs::remove_all(dir);
}

}  // namespace
