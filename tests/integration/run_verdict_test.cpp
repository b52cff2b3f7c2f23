// The failures of issue 11 that said they succeeded, reproduced with real processes on loopback:
// each run now carries its verdict in summary.json, prints it, and exits non-zero where it could
// not do its job. Also what the outputs say about what made them, and --version on every tool.
#include <google/protobuf/io/zero_copy_stream_impl.h>
#include <google/protobuf/util/delimited_message_util.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "idl/run_record.pb.h"
#include "idl/run_summary.pb.h"
#include "tests/integration/process_util.hpp"

namespace {

namespace fs = std::filesystem;
using tacc::testing::kBin;
using tacc::testing::kSar;
using tacc::testing::read_file;
using tacc::testing::run_command;
using tacc::testing::with;

using tacc::testing::summary_of;

std::string reasons(const tacc::idl::RunSummary& s) {
  std::string out;
  for (const auto& r : s.invalid_reasons()) out += r + "\n";
  return out;
}

class ProcessRunVerdict : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("tacc_run_verdict_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override {
    for (const auto& dir : launched_)
      for (pid_t pid : tacc::testing::launched_pids(dir)) {
        EXPECT_FALSE(tacc::testing::alive(pid)) << "stray process " << pid << " of " << dir;
        if (tacc::testing::alive(pid)) kill(pid, SIGKILL);
      }
    fs::remove_all(root_);
  }
  // tacc_launch in the background (output to DIR.log), returned once every agent has started.
  tacc::Result<tacc::launch::Process> start_launch(const fs::path& dir,
                                                   const std::vector<std::string>& args) {
    launched_.push_back(dir);
    fs::create_directories(dir);
    tacc::launch::ProcessOptions o;
    o.merge_stderr = true;
    o.stdout_file = dir.string() + ".log";
    o.timeout = tacc::testing::kCommandTimeout;
    auto launcher = tacc::launch::Process::start(
        with({kBin + "/tacc_launch", "--scenario", kSar, "--out", dir.string()}, args), o);
    if (!launcher) return launcher;
    wait_for_agents(dir);
    return launcher;
  }
  static void wait_for_agents(const fs::path& dir) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < deadline) {
      int started = 0;
      for (int a = 0; a < 10; ++a)
        started +=
            read_file(dir / "logs" / ("agent_" + std::to_string(a) + ".log")).find("started") !=
            std::string::npos;
      if (started == 10) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  // A machine too loaded to run the channel for `how_long`: the channel is stopped, then resumed.
  static void starve(pid_t pid, std::chrono::milliseconds how_long) {
    ASSERT_EQ(kill(pid, SIGSTOP), 0);
    std::this_thread::sleep_for(how_long);
    ASSERT_EQ(kill(pid, SIGCONT), 0);
  }

  fs::path root_;
  std::vector<fs::path> launched_;
};

// Issue 11: "tacc_channel with no agent started: exit 0, "converged": true, 10 of 10 nodes lost,
// 20 tasks unassigned."
TEST_F(ProcessRunVerdict, AChannelWhoseAgentsNeverConnectFailsAndSaysSo) {
  const fs::path dir = root_ / "no_agents";
  auto r = run_command({kBin + "/tacc_channel", "--scenario", kSar, "--nodes", "process",
                        "--discovery-timeout-s", "1", "--quiet", "--out", dir.string()});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("tacc_channel: run FAILED (not a result):\n"
                          "tacc_channel:   no node ever connected (10 of 10): nothing ran\n"),
            std::string::npos)
      << r.output;
  const auto s = summary_of(dir);  // written all the same, for the diagnosis
  EXPECT_FALSE(s.valid());
  EXPECT_TRUE(s.failed());
  EXPECT_EQ(s.never_connected_size(), 10);
  EXPECT_EQ(s.nodes(0).down_reason(), "never connected");
}

// Issue 11: "tacc_launch --clock realtime --scale 4, three times back to back on a loaded host:
// not converged with 6 of 10 nodes marked down / converged at frame 20 / converged at frame 70",
// each with exit 0 and no warning.
TEST_F(ProcessRunVerdict, ARealtimeRunOnAMachineTooLoadedToKeepUpIsRefusedAsAResult) {
  const fs::path dir = root_ / "loaded";
  auto launcher = start_launch(dir, {"--clock", "realtime", "--scale", "4", "--frames", "600"});
  ASSERT_TRUE(launcher) << launcher.error().message;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto pids = tacc::testing::launched_pids(dir);
  ASSERT_EQ(pids.size(), 11u);
  starve(pids[0], std::chrono::milliseconds(400));  // the channel
  const int code = launcher->wait().exit_code();
  const std::string output = read_file(dir.string() + ".log");
  EXPECT_EQ(code, 1) << output;
  const auto s = summary_of(dir);
  EXPECT_GT(s.realtime().max_lag_s(), s.realtime().max_lag_bound_s());
  EXPECT_FALSE(s.valid());
  EXPECT_TRUE(s.failed());
  EXPECT_NE(reasons(s).find("the realtime clock fell "), std::string::npos) << reasons(s);
  // The lag is the first reason; on a loaded machine other failures (every node lost) may follow.
  EXPECT_NE(output.find("tacc_launch: the run failed (not a result): the realtime clock fell "),
            std::string::npos)
      << output;
  // The table says it is not a result, and shows none of its figures.
  EXPECT_NE(output.find("NO: the run failed, not a result"), std::string::npos) << output;
  EXPECT_NE(output.find("not reported (the run failed; see summary.json)"), std::string::npos)
      << output;
  EXPECT_EQ(output.find("conflict ratio (eq. 19)"), std::string::npos) << output;
  EXPECT_NE(output.find("NOT A RESULT (the run failed)"), std::string::npos) << output;
}

// Issue 11: "After SIGTERM/SIGINT to tacc_launch, summary.json lists healthy agents as lost (1, 7,
// 10, 1 of 10 in four runs)."
TEST_F(ProcessRunVerdict, AnInterruptedRunNamesNoHealthyAgentAsLost) {
  for (int sig : {SIGTERM, SIGINT, SIGTERM, SIGINT}) {
    const fs::path dir = root_ / ("interrupted_" + std::to_string(launched_.size()));
    auto launcher = start_launch(dir, {"--frames", "100000", "--quiet"});  // virtual clock
    ASSERT_TRUE(launcher) << launcher.error().message;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    ASSERT_EQ(kill(launcher->pid(), sig), 0);
    EXPECT_EQ(launcher->wait().exit_code(), 130);
    const auto s = summary_of(dir);
    EXPECT_EQ(s.lost_nodes_size(), 0) << sig << ": " << reasons(s);
    for (const auto& n : s.nodes()) EXPECT_EQ(n.status(), "ok") << sig << ": node " << n.node();
    EXPECT_TRUE(s.interrupted());
    EXPECT_FALSE(s.valid());
    EXPECT_NE(reasons(s).find("interrupted after "), std::string::npos) << reasons(s);
    EXPECT_GT(s.steps_run(), 0);
  }
}

// Issue 11: "base_reward 1e308 passes validation, every node is then dropped ("non-finite bid"),
// exit 0, "conflict-free yes", 20 of 20 unassigned."
TEST_F(ProcessRunVerdict, ARewardNoBidCanCarryIsRefusedBeforeAnyProcessStarts) {
  std::string text = read_file(kSar);
  // The first task's own base_reward raised (a second "reward" key would be refused as a
  // duplicate before the bound is checked).
  const std::string from = "\"base_reward\": 1.0";
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), "\"base_reward\": 1e308");
  const fs::path scenario = root_ / "huge_reward.json";
  std::ofstream(scenario) << text;
  for (const char* tool : {"tacc_launch", "tacc_channel"}) {
    const fs::path dir = root_ / (std::string("huge_") + tool);
    auto r = run_command({kBin + "/" + tool, "--scenario", scenario.string(), "--nodes", "virtual",
                          "--quiet", "--out", dir.string()});
    EXPECT_EQ(r.exit_code, 2) << tool << "\n" << r.output;
    EXPECT_NE(r.output.find(".reward.base_reward: must be at most 1e+30"), std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(dir / "logs" / "pids.txt")) << tool;
  }
}

TEST_F(ProcessRunVerdict, AKilledAgentMakesTheRunInvalidAndTheTableSaysWhy) {
  const fs::path dir = root_ / "killed";
  auto launcher = start_launch(dir, {"--frames", "4000"});
  ASSERT_TRUE(launcher) << launcher.error().message;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto pids = tacc::testing::launched_pids(dir);  // channel, then agents 0..9
  ASSERT_EQ(pids.size(), 11u);
  ASSERT_EQ(kill(pids[1 + 6], SIGKILL), 0);
  EXPECT_EQ(launcher->wait().exit_code(), 0);  // the others did the job
  const std::string output = read_file(dir.string() + ".log");
  const auto s = summary_of(dir);
  EXPECT_FALSE(s.valid());
  EXPECT_FALSE(s.failed());
  EXPECT_NE(reasons(s).find("1 of 10 node lost during the run: 6 at frame "), std::string::npos)
      << reasons(s);
  EXPECT_EQ(s.nodes(6).down_reason(), "no uplink");
  EXPECT_NE(output.find("tacc_channel: run INVALID:\n"), std::string::npos) << output;
  EXPECT_NE(output.find("valid                        NO\n"), std::string::npos) << output;
  EXPECT_NE(output.find("(lost: no uplink)"), std::string::npos) << output;
}

TEST_F(ProcessRunVerdict, TheSummaryAndTheRecordSayWhatMadeTheRun) {
  const fs::path dir = root_ / "made";
  const std::string policy = std::string(TACC_SOURCE_DIR) + "/launch/policies/sar_10uav_20tasks.pb";
  auto r = run_command({kBin + "/tacc_launch", "--scenario", kSar, "--nodes", "mixed:3", "--seed",
                        "4", "--gate", "policy:" + policy, "--quiet", "--out", dir.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = summary_of(dir);
  EXPECT_TRUE(s.valid()) << reasons(s);
  EXPECT_EQ(s.algorithm(), "tacc");
  const auto& p = s.provenance();
  EXPECT_EQ(p.tool(), "tacc_channel");
  EXPECT_FALSE(p.tool_version().empty());
  EXPECT_EQ(p.command_line().rfind(kBin + "/tacc_channel --scenario ", 0), 0u) << p.command_line();
  ASSERT_EQ(p.launched_by_size(), 1);
  EXPECT_EQ(p.launched_by(0).rfind(kBin + "/tacc_launch --scenario " + kSar, 0), 0u)
      << p.launched_by(0);
  EXPECT_EQ(p.gate(), "policy:" + policy);
  EXPECT_EQ(p.policy_checksum().size(), 16u);
  EXPECT_EQ(p.scenario_file(), kSar);
  EXPECT_EQ(p.scenario_digest().size(), 16u);
  EXPECT_EQ(p.seed(), 4u);
  EXPECT_EQ(s.seed(), 4u);
  // record.pb's header holds the same.
  std::ifstream in(dir / "record.pb", std::ios::binary);
  google::protobuf::io::IstreamInputStream raw(&in);
  tacc::idl::RecordHeader header;
  ASSERT_TRUE(google::protobuf::util::ParseDelimitedFromZeroCopyStream(&header, &raw, nullptr));
  EXPECT_EQ(header.provenance().SerializeAsString(), p.SerializeAsString());
  EXPECT_GT(header.verdict_bounds().max_missing_share(), 0.0);
}

TEST_F(ProcessRunVerdict, EveryToolAnswersVersion) {
  std::string version;
  for (const char* tool : {"tacc_agent", "tacc_channel", "tacc_launch", "tacc_trainer", "tacc_eval",
                           "tacc_sar", "tacc_experiment", "tacc_allocate", "tacc_replay"}) {
    auto r = run_command({kBin + "/" + tool, "--version"});
    EXPECT_EQ(r.exit_code, 0) << tool << ": " << r.output;
    ASSERT_EQ(r.output.rfind(std::string(tool) + " ", 0), 0u) << r.output;
    const std::string v = r.output.substr(std::string(tool).size() + 1);
    if (version.empty()) version = v;
    EXPECT_EQ(v, version) << tool;  // one build, one version
  }
}

}  // namespace
