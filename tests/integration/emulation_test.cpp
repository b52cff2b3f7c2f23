// The emulation as users run it: tacc_launch starting tacc_channel and tacc_agent processes that
// talk over Fast DDS on loopback. Every test checks afterwards that no process it started is
// left and that no DDS shared-memory segment was left in /dev/shm.
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <sstream>
#include <thread>

#include "agent/gate/gate_policy.hpp"
#include "idl/eval_summary.pb.h"
#include "idl/run_summary.pb.h"
#include "tests/integration/process_util.hpp"

namespace {

namespace fs = std::filesystem;
using tacc::testing::read_file;
using tacc::testing::run_command;
using tacc::testing::with;

using tacc::testing::kBin;
using tacc::testing::kSar;

using tacc::testing::summary_of;

class Emulation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("tacc_emulation_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  void SetUp() override { shm_before_ = tacc::testing::dds_shm_snapshot(); }
  void TearDown() override {
    for (const auto& dir : launched_)
      for (pid_t pid : tacc::testing::launched_pids(dir)) {
        EXPECT_FALSE(tacc::testing::alive(pid)) << "stray process " << pid << " of " << dir;
        if (tacc::testing::alive(pid)) kill(pid, SIGKILL);
      }
    for (const auto& e : tacc::testing::dds_shm_left(shm_before_))
      ADD_FAILURE() << "/dev/shm/" << e << " left";
  }
  // Runs tacc_launch to completion.
  tacc::testing::ProcessRun launch(const std::string& name, const std::vector<std::string>& args) {
    launched_.push_back(root_ / name);
    return run_command(with(
        {kBin + "/tacc_launch", "--scenario", kSar, "--out", (root_ / name).string(), "--quiet"},
        args));
  }
  // The reference: the same episode with every node virtual, inside the channel process.
  std::string reference_frames(uint64_t seed) {
    const fs::path dir = root_ / ("reference_" + std::to_string(seed));
    if (!fs::exists(dir / "frames.csv")) {
      auto r = run_command({kBin + "/tacc_channel", "--scenario", kSar, "--nodes", "virtual",
                            "--quiet", "--seed", std::to_string(seed), "--out", dir.string()});
      EXPECT_EQ(r.exit_code, 0) << r.output;
    }
    return read_file(dir / "frames.csv");
  }
  static inline fs::path root_;
  std::vector<fs::path> launched_;
  std::set<std::string> shm_before_;
};

TEST_F(Emulation, TenAgentProcessesOnTheSarScenarioConvergeConflictFree) {
  auto r = launch("process", {"--nodes", "process"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = summary_of(root_ / "process");
  EXPECT_TRUE(s.converged());
  EXPECT_EQ(s.metrics().conflict_ratio(), 0.0);
  EXPECT_EQ(s.metrics().unassigned_tasks(), 0);
  EXPECT_EQ(s.lost_nodes_size(), 0);
  ASSERT_EQ(s.nodes_size(), 10);
  for (const auto& n : s.nodes()) {
    EXPECT_EQ(n.kind(), "process");
    EXPECT_EQ(n.status(), "ok");
    EXPECT_GT(n.rounds(), 0);
  }
  EXPECT_EQ(s.channel().invalid_uplinks(), 0);
  EXPECT_EQ(s.channel().missing_uplinks(), 0);
  EXPECT_EQ(tacc::testing::launched_pids(root_ / "process").size(), 11u);  // channel + 10 agents
}

// Over UDP loopback (the default) and over shared memory (TACC_DDS_TRANSPORT=shm, inherited by
// the launched processes).
TEST_F(Emulation, VirtualMixedAndProcessNodesGiveByteIdenticalFramesCsv) {
  const std::string reference = reference_frames(1);
  ASSERT_FALSE(reference.empty());
  for (const char* transport : {"udp", "shm"})
    for (const char* nodes : {"process", "virtual", "mixed:5"}) {
      setenv("TACC_DDS_TRANSPORT", transport, 1);
      const std::string name = std::string("identical_") + transport + "_" +
                               (nodes[0] == 'm' ? "mixed" : nodes);
      auto r = launch(name, {"--nodes", nodes});
      unsetenv("TACC_DDS_TRANSPORT");
      ASSERT_EQ(r.exit_code, 0) << nodes << " " << transport << "\n" << r.output;
      EXPECT_EQ(read_file(root_ / name / "frames.csv"), reference) << nodes << " " << transport;
    }
}

TEST_F(Emulation, LookaheadSkipsRoundTripsAndFramesCsvStaysByteIdentical) {
  const std::string reference = reference_frames(1);
  ASSERT_FALSE(reference.empty());
  // The frame-by-frame protocol, for comparison: every node answers every frame.
  for (const char* nodes : {"process", "mixed:5"}) {
    const std::string name = std::string("frame_by_frame_") + (nodes[0] == 'm' ? "mixed" : nodes);
    auto r = launch(name, {"--nodes", nodes, "--lookahead", "off"});
    ASSERT_EQ(r.exit_code, 0) << nodes << "\n" << r.output;
    EXPECT_EQ(read_file(root_ / name / "frames.csv"), reference) << nodes;
    const auto fp = summary_of(root_ / name).frame_protocol();
    EXPECT_FALSE(fp.lookahead());
    const int dds_nodes = nodes[0] == 'm' ? 5 : 10;
    EXPECT_EQ(fp.dds_nodes(), dds_nodes);
    EXPECT_EQ(fp.round_trips(), fp.frames() * dds_nodes);
    EXPECT_EQ(fp.oneway_downlinks(), 0);
    EXPECT_EQ(fp.silent_frames(), 0);
  }
  // Lookahead (the default), on the same episode: fewer round trips, frames without traffic.
  auto r = launch("lookahead", {"--nodes", "process", "--lookahead", "on"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_file(root_ / "lookahead" / "frames.csv"), reference);
  const auto s = summary_of(root_ / "lookahead");
  const auto& fp = s.frame_protocol();
  EXPECT_TRUE(fp.lookahead());
  EXPECT_EQ(fp.frames(), s.steps_run());
  EXPECT_LT(fp.round_trips(), fp.frames() * 10 / 2);
  EXPECT_GT(fp.oneway_downlinks(), 0);
  EXPECT_GT(fp.silent_frames(), 0);
  EXPECT_NEAR(fp.round_trips_per_frame(), static_cast<double>(fp.round_trips()) / fp.frames(),
              1e-9);
  EXPECT_TRUE(s.valid());
  EXPECT_EQ(s.channel().missing_uplinks(), 0);
  auto bad = run_command({kBin + "/tacc_launch", "--scenario", kSar, "--out",
                          (root_ / "badlookahead").string(), "--lookahead", "maybe"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--lookahead: must be on or off"), std::string::npos) << bad.output;
}

TEST_F(Emulation, GatesRunTheSameInAgentProcessesAndVirtualNodes) {
  // A policy of the latest feature set: agent processes read its channel features from the
  // Downlink (the wire conversion itself: DdsWire.TheFeedbackCrossesTheWireUnchanged).
  const std::string set3 = (root_ / "set3.pb").string();
  ASSERT_TRUE(tacc::agent::GatePolicy::initial({tacc::agent::kObservationSize, 16, 2}, 3,
                                               tacc::agent::FeatureSet::kV3)
                  .save(set3));
  const std::string policy_gate = "policy:" + set3;
  // The default general gate: an ensemble of three networks with the news-fits rule, which the
  // agent processes read from the Downlink's slot occupancy.
  const std::string general_gate =
      "policy:" + std::string(TACC_SOURCE_DIR) + "/launch/policies/tacc_general.pb";
  for (const std::string& gate :
       {std::string("event"), std::string("random:0.5"), policy_gate, general_gate}) {
    const std::string tag = gate[0] == 'e'           ? "event"
                            : gate[0] == 'r'         ? "random"
                            : gate == general_gate ? "general"
                                                     : "policy";
    auto r = launch("gate_" + tag, {"--nodes", "mixed:6", "--gate", gate});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    auto v =
        run_command({kBin + "/tacc_channel", "--scenario", kSar, "--nodes", "virtual", "--quiet",
                     "--gate", gate, "--out", (root_ / ("gate_virtual_" + tag)).string()});
    ASSERT_EQ(v.exit_code, 0) << v.output;
    EXPECT_EQ(read_file(root_ / ("gate_" + tag) / "frames.csv"),
              read_file(root_ / ("gate_virtual_" + tag) / "frames.csv"))
        << gate;
    EXPECT_NE(read_file(root_ / ("gate_" + tag) / "frames.csv"), reference_frames(1)) << gate;
  }
  auto bad = run_command({kBin + "/tacc_launch", "--scenario", kSar, "--out",
                          (root_ / "badgate").string(), "--gate", "policy:/nonexistent.pb"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("cannot open policy file"), std::string::npos) << bad.output;
}

// Over UDP loopback and over shared memory (TACC_DDS_TRANSPORT=shm): a killed agent leaves Fast
// DDS files in /dev/shm with shared memory, which tacc_launch removes (TearDown checks that none
// is left).
TEST_F(Emulation, KilledAgentIsNamedInTheSummaryAndTheOthersStillConverge) {
  for (const std::string transport : {"udp", "shm"}) {
    const fs::path dir = root_ / (std::string("kill_") + transport);
    launched_.push_back(dir);
    std::thread runner([&] {
      auto r = run_command({"/usr/bin/env", "TACC_DDS_TRANSPORT=" + transport,
                            kBin + "/tacc_launch", "--scenario", kSar, "--frames", "4000",
                            "--quiet", "--out", dir.string()});
      EXPECT_EQ(r.exit_code, 0) << r.output;
    });
    // Wait until agent 3 has started its episode, then kill it without warning.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    pid_t victim = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      if (read_file(dir / "logs" / "agent_3.log").find("started") != std::string::npos) {
        const auto pids = tacc::testing::launched_pids(dir);  // channel, then agents 0..9
        if (pids.size() == 11) victim = pids[4];
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_NE(victim, 0) << "agent 3 never started";
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ASSERT_EQ(kill(victim, SIGKILL), 0);
    runner.join();
    const auto s = summary_of(dir);
    ASSERT_EQ(s.lost_nodes_size(), 1);
    EXPECT_EQ(s.lost_nodes(0), 3);
    EXPECT_EQ(s.nodes(3).status(), "down");
    EXPECT_GT(s.nodes(3).down_at_frame(), 0);
    EXPECT_TRUE(s.converged());  // the other nine among themselves
    EXPECT_EQ(s.metrics().conflict_ratio(), 0.0);
    for (int i = 0; i < 10; ++i) {
      if (i == 3) continue;
      EXPECT_EQ(s.nodes(i).status(), "ok") << i;
    }
  }
}

// On the realtime clock the machine's load decides the lag, so the test cannot pick the outcome:
// it checks that the verdict follows the measured lag. Within the bound the run is a result (exit
// 0, converged on frame 136 as on the virtual clock); beyond it the run is refused (exit 1, failed,
// the reason quoting the lag), never reported as a success.
TEST_F(Emulation, RealtimeRunCompletesAndReportsItsLag) {
  const auto t0 = std::chrono::steady_clock::now();
  auto r = launch("realtime", {"--clock", "realtime", "--scale", "4"});
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;
  const auto s = summary_of(root_ / "realtime");
  EXPECT_EQ(s.clock(), "realtime");
  EXPECT_EQ(s.realtime().scale(), 4.0);
  EXPECT_GE(s.realtime().max_lag_s(), 0.0);
  EXPECT_GE(s.realtime().wall_time_s(), s.steps_run() * 0.02208 / 4 * 0.95);  // paced
  EXPECT_GE(wall, s.realtime().wall_time_s());
  EXPECT_NE(read_file(root_ / "realtime" / "summary.json").find("\"max_lag_s\""),
            std::string::npos);
  const double bound = s.verdict_bounds().max_lag_s();
  EXPECT_NEAR(bound, 5 * 0.02208 / 4, 1e-6);
  if (s.realtime().max_lag_s() <= bound) {
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_FALSE(s.failed());
    EXPECT_TRUE(s.converged());
    EXPECT_EQ(s.steps_run(), 136);
  } else {
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_TRUE(s.failed());
    EXPECT_FALSE(s.valid());
    ASSERT_GT(s.invalid_reasons_size(), 0);
    EXPECT_NE(s.invalid_reasons(0).find("the realtime clock fell"), std::string::npos)
        << s.invalid_reasons(0);
    EXPECT_NE(r.output.find("run FAILED (not a result)"), std::string::npos) << r.output;
  }
}

TEST_F(Emulation, TwoRunsStartedAtOnceDoNotInterfere) {
  const std::string ref1 = reference_frames(1), ref2 = reference_frames(2);
  ASSERT_NE(ref1, ref2);
  tacc::testing::ProcessRun a{}, b{};
  std::thread ta([&] { a = launch("twin_a", {"--seed", "1"}); });
  std::thread tb([&] { b = launch("twin_b", {"--seed", "2"}); });
  ta.join();
  tb.join();
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(read_file(root_ / "twin_a" / "frames.csv"), ref1);
  EXPECT_EQ(read_file(root_ / "twin_b" / "frames.csv"), ref2);
  EXPECT_EQ(summary_of(root_ / "twin_a").channel().invalid_uplinks(), 0);
  EXPECT_EQ(summary_of(root_ / "twin_b").channel().invalid_uplinks(), 0);
}

TEST_F(Emulation, ReplayReproducesTheSummaryFromTheRecordAlone) {
  auto r = launch("replayed", {"--nodes", "mixed:4"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path copy = root_ / "replay_input";
  fs::create_directories(copy);
  fs::copy_file(root_ / "replayed" / "record.pb", copy / "record.pb");  // nothing else
  auto rr = run_command({kBin + "/tacc_replay", "--record", (copy / "record.pb").string(), "--out",
                         (root_ / "replay_out").string()});
  ASSERT_EQ(rr.exit_code, 0) << rr.output;
  auto live = summary_of(root_ / "replayed");
  auto replayed = summary_of(root_ / "replay_out");
  live.clear_wall_time_s();
  live.mutable_realtime()->clear_wall_time_s();
  live.mutable_realtime()->clear_scale();
  EXPECT_EQ(live.startup().dds_nodes(), 4);  // how the run started is not in the record
  live.clear_startup_s();
  live.clear_startup();
  EXPECT_TRUE(live.frame_protocol().lookahead());  // nor how the channel reached its nodes
  EXPECT_EQ(live.frame_protocol().dds_nodes(), 4);
  live.clear_frame_protocol();
  EXPECT_EQ(live.SerializeAsString(), replayed.SerializeAsString());
  EXPECT_EQ(read_file(root_ / "replayed" / "frames.csv"),
            read_file(root_ / "replay_out" / "frames.csv"));
}

// Starts tacc_launch in the background on a long realtime episode (its output to DIR.log); returns
// it once every child has started its episode (agents' logs say so).
tacc::Result<tacc::launch::Process> start_long_run(const fs::path& dir,
                                                   std::vector<fs::path>& launched) {
  launched.push_back(dir);
  return tacc::testing::start_when_agents_started(
      {kBin + "/tacc_launch", "--scenario", kSar, "--out", dir.string(), "--clock", "realtime",
       "--frames", "100000", "--quiet"},
      dir, 10);
}

TEST_F(Emulation, CtrlCTearsTheWholeRunDown) {
  auto launcher = start_long_run(root_ / "interrupted", launched_);
  ASSERT_TRUE(launcher) << launcher.error().message;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(kill(launcher->pid(), SIGINT), 0);
  EXPECT_EQ(launcher->wait().exit_code(), 130);
  // TearDown checks that no child is left and no segment stays in /dev/shm.
}

TEST_F(Emulation, TheChannelDyingStopsEveryAgent) {
  const fs::path dir = root_ / "channel_killed";
  auto launcher = start_long_run(dir, launched_);
  ASSERT_TRUE(launcher) << launcher.error().message;
  const auto pids = tacc::testing::launched_pids(dir);
  ASSERT_EQ(pids.size(), 11u);
  ASSERT_EQ(kill(pids[0], SIGKILL), 0);  // the channel
  EXPECT_EQ(launcher->wait().exit_code(), 1);
}

TEST_F(Emulation, TrainerResumesFromItsCheckpointAndContinuesTheCurve) {
  const fs::path dir = root_ / "trainer";
  const std::vector<std::string> base{
      kBin + "/tacc_trainer",     "--quiet", "--scenario", kSar,
      "--episodes-per-iteration", "2",       "--out",      dir.string()};
  auto a = run_command(with(base, {"--iterations", "3"}));
  ASSERT_EQ(a.exit_code, 0) << a.output;
  auto b = run_command(with(base, {"--iterations", "5", "--resume"}));  // the run's total
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_NE(b.output.find("resumed after iteration 3"), std::string::npos) << b.output;
  const std::string text = read_file(dir / "training.csv");
  // What made it, before the header.
  EXPECT_EQ(text.rfind("# tool: tacc_trainer\n# tool_version: ", 0), 0u) << text;
  EXPECT_NE(text.find("\n# command_line: " + kBin + "/tacc_trainer --quiet --scenario "),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("\n# scenario_digest: "), std::string::npos) << text;
  std::stringstream csv(tacc::testing::without_comments(text));
  std::string line;
  std::getline(csv, line);  // header
  int expected = 1;
  while (std::getline(csv, line)) EXPECT_EQ(std::stoi(line.substr(0, line.find(','))), expected++);
  EXPECT_EQ(expected, 6);  // iterations 1..5, one header
  // A corrupted checkpoint is refused and nothing is overwritten.
  std::string bytes = read_file(dir / "checkpoint.pb");
  bytes[bytes.size() / 3] ^= 0x5A;
  std::ofstream(dir / "checkpoint.pb", std::ios::binary) << bytes;
  auto c = run_command(with(base, {"--iterations", "1", "--resume"}));
  EXPECT_EQ(c.exit_code, 2) << c.output;
  EXPECT_EQ(read_file(dir / "checkpoint.pb"), bytes);
}

TEST_F(Emulation, EvalReportsMeansWithConfidenceIntervalsAgainstAcbba) {
  const std::vector<std::string> base{kBin + "/tacc_eval", "--scenario", kSar,   "--gate", "event",
                                      "--seeds",           "1-4",        "--out"};
  auto one = run_command(with(base, {(root_ / "eval1").string(), "--threads", "1"}));
  ASSERT_EQ(one.exit_code, 0) << one.output;
  auto two = run_command(with(base, {(root_ / "eval2").string(), "--threads", "2"}));
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const std::string json = read_file(root_ / "eval1" / "summary.json");
  tacc::idl::EvalSummary a, b;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &a).ok());
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(read_file(root_ / "eval2" / "summary.json"), &b)
          .ok());
  // Threads do not change results; the command lines differ (--out, --threads).
  EXPECT_EQ(a.provenance().tool(), "tacc_eval");
  EXPECT_EQ(a.provenance().gate(), "event");
  EXPECT_EQ(a.provenance().scenario_file(), kSar);
  EXPECT_EQ(a.provenance().scenario_digest().size(), 16u);
  a.mutable_provenance()->clear_command_line();
  b.mutable_provenance()->clear_command_line();
  EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString());
  for (const char* field : {"\"overhead_bytes_per_frame\"", "\"convergence_ms\"", "\"ci95\"",
                            "\"change_vs_acbba_pct\"", "\"episodes\": 4"})
    EXPECT_NE(json.find(field), std::string::npos) << field;
  auto bad = run_command({kBin + "/tacc_eval", "--scenario", kSar, "--gate", "event", "--seeds",
                          "9-3", "--out", (root_ / "eval3").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--seeds: must be A-B"), std::string::npos) << bad.output;
}

TEST_F(Emulation, BadInputIsRefusedWithExitCode2) {
  auto r = run_command({kBin + "/tacc_launch", "--scenario", kSar, "--out",
                        (root_ / "bad").string(), "--nodes", "mixed:11"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("mixed:K needs 0 <= K <= 10"), std::string::npos) << r.output;
  r = run_command({kBin + "/tacc_launch", "--scenario", kSar, "--out", (root_ / "bad").string(),
                   "--clock", "sundial"});
  EXPECT_EQ(r.exit_code, 2);
  r = run_command({kBin + "/tacc_agent", "--node", "12", "--scenario", kSar});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("the scenario has 10 agents"), std::string::npos) << r.output;
  r = run_command({kBin + "/tacc_agent", "--node", "1", "--scenario", kSar, "--profile",
                   "/nonexistent.xml", "--timeout-s", "1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("not found"), std::string::npos) << r.output;
}

}  // namespace
