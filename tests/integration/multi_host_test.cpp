// A multi-host run from a hosts file (tacc_launch --hosts): three "hosts" that are network
// namespaces this test creates, a channel host and two agent hosts, each with one veth whose other
// end is a port of a bridge inside a fourth namespace, with the addresses 10.77.0.1-3 that exist
// only there. The launcher starts the channel and the agents through `ip netns exec NS`, the
// hosts' command prefix; the channel host's address is the run's discovery server.
// Nothing is sent on the machine's real interfaces, by construction: every link is created inside
// the test's namespaces (veths are made in the bridge's namespace with their peer put straight
// into a host's: none ever exists in the machine's own), every DDS socket of the run is bound to a
// 10.77.0.x address, and the hosts' only route is the bridge, which has no port outside. The test
// checks that the traffic went over the veths (their counters), that no process is left in any
// namespace after the launcher returns, and that the namespaces are gone at the end.
// Needs root and `ip netns` (CI runs as root); skipped with the reason otherwise.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/integration/process_util.hpp"
#include "tests/integration/training_runs.hpp"

namespace {

namespace fs = std::filesystem;
using tacc::testing::kBin;
using tacc::testing::kSar;
using tacc::testing::read_file;
using tacc::testing::run_command;
using tacc::testing::summary_of;
using Argv = std::vector<std::string>;

class MultiHost : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "network namespaces need root";
    if (run_command({"ip", "netns", "list"}).exit_code != 0) GTEST_SKIP() << "no 'ip netns' here";
    tag_ = std::to_string(getpid());
    bridge_ = "tacc_mh_br_" + tag_;
    hosts_ = {"tacc_mh_ch_" + tag_, "tacc_mh_h1_" + tag_, "tacc_mh_h2_" + tag_};
    if (auto r = run_command({"ip", "netns", "add", bridge_}); r.exit_code != 0)
      GTEST_SKIP() << "cannot create network namespaces here: " << r.output;
    made_.push_back(bridge_);
    // Inside a chroot `ip netns add` works but entering the namespace does not (ip remounts /).
    if (auto r = run_command({"ip", "netns", "exec", bridge_, "true"}); r.exit_code != 0)
      GTEST_SKIP() << "cannot enter network namespaces here: " << r.output;
    std::vector<Argv> setup{{"ip", "-n", bridge_, "link", "add", "br0", "type", "bridge"},
                            {"ip", "-n", bridge_, "link", "set", "br0", "up"}};
    for (size_t h = 0; h < hosts_.size(); ++h) {
      const std::string port = veth(h), address = "10.77.0." + std::to_string(h + 1) + "/24";
      setup.push_back({"ip", "netns", "add", hosts_[h]});
      setup.push_back({"ip", "-n", bridge_, "link", "add", port, "type", "veth", "peer", "name",
                       "eth0", "netns", hosts_[h]});
      setup.push_back({"ip", "-n", bridge_, "link", "set", port, "master", "br0"});
      setup.push_back({"ip", "-n", bridge_, "link", "set", port, "up"});
      setup.push_back({"ip", "-n", hosts_[h], "addr", "add", address, "dev", "eth0"});
      setup.push_back({"ip", "-n", hosts_[h], "link", "set", "eth0", "up"});
      setup.push_back({"ip", "-n", hosts_[h], "link", "set", "lo", "up"});
    }
    for (const Argv& cmd : setup) {
      auto r = run_command(cmd);
      if (cmd[1] == "netns" && cmd[2] == "add" && r.exit_code == 0) made_.push_back(cmd[3]);
      ASSERT_EQ(r.exit_code, 0) << tacc::testing::command_line(cmd) << ": " << r.output;
    }
    dir_ = fs::temp_directory_path() / ("tacc_multi_host_test_" + tag_);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "hosts.json") << R"({"hosts": [
  {"name": "ground", "address": "10.77.0.1", "prefix": ["ip", "netns", "exec", ")" << hosts_[0]
                                       << R"("], "channel": true},
  {"name": "h1", "address": "10.77.0.2", "prefix": ["ip", "netns", "exec", ")" << hosts_[1]
                                       << R"("], "agents": [0, 1, 2, 3, 4]},
  {"name": "h2", "address": "10.77.0.3", "prefix": ["ip", "netns", "exec", ")" << hosts_[2]
                                       << R"("], "agents": [5, 6, 7, 8, 9]}]})";
    // The same hosts, h2's agents named by the scenario (agents[5..9].host) instead.
    std::string hosts = read_file(dir_ / "hosts.json");
    hosts.replace(hosts.rfind(", \"agents\": [5, 6, 7, 8, 9]"),
                  std::string(", \"agents\": [5, 6, 7, 8, 9]").size(), "");
    std::ofstream(dir_ / "hosts_by_scenario.json") << hosts;
    std::string json = read_file(kSar);
    size_t at = 0;
    for (int a = 0; a < 10; ++a) {
      at = json.find("\"capacity\"", at);
      ASSERT_NE(at, std::string::npos);
      if (a >= 5) json.insert(at, "\"host\": \"h2\", ");
      at += 20;
    }
    std::ofstream(dir_ / "sar_hosts.json") << json;
  }
  void TearDown() override {
    for (const std::string& ns : made_) {  // whatever still runs inside (a failed test)
      std::stringstream pids(run_command({"ip", "netns", "pids", ns}).output);
      for (long pid; pids >> pid;) kill(static_cast<pid_t>(pid), SIGKILL);
      run_command({"ip", "netns", "del", ns});
    }
    if (!made_.empty()) {
      const std::string left = run_command({"ip", "netns", "list"}).output;
      for (const std::string& ns : made_)
        EXPECT_EQ(left.find(ns), std::string::npos) << "namespace " << ns << " left";
      const std::string links = run_command({"ip", "-o", "link", "show"}).output;
      for (size_t h = 0; h < hosts_.size(); ++h)
        EXPECT_EQ(links.find(veth(h) + "@"), std::string::npos) << "link " << veth(h) << " left";
    }
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  // The bridge's port to host h (named after the test's pid, inside the bridge's namespace).
  std::string veth(size_t h) const {
    return "tmh" + std::to_string(getpid() % 100000) + "p" + std::to_string(h);
  }
  // A counter of host h's eth0 (/sys as `ip netns exec` mounts it for the namespace).
  long counter(size_t h, const std::string& name) {
    auto r = run_command(
        {"ip", "netns", "exec", hosts_[h], "cat", "/sys/class/net/eth0/statistics/" + name});
    return r.exit_code == 0 ? std::stol(r.output) : -1;
  }
  // Every namespace of the test is empty of processes.
  void expect_no_process_left() {
    for (const std::string& ns : made_)
      EXPECT_EQ(run_command({"ip", "netns", "pids", ns}).output, "") << "processes left in " << ns;
  }
  tacc::testing::ProcessRun launch(const fs::path& out, const Argv& more = {}) {
    return run_command(tacc::testing::with(
        {kBin + "/tacc_launch", "--scenario", kSar, "--hosts", (dir_ / "hosts.json").string(),
         "--out", out.string(), "--quiet"},
        more));
  }
  // The scenario naming h2 for agents 5-9 and a hosts file that does not list them.
  tacc::testing::ProcessRun launch_by_scenario(const fs::path& out) {
    return run_command({kBin + "/tacc_launch", "--scenario", (dir_ / "sar_hosts.json").string(),
                        "--hosts", (dir_ / "hosts_by_scenario.json").string(), "--out",
                        out.string(), "--quiet", "--security", "off"});
  }
  std::string tag_, bridge_;
  std::vector<std::string> hosts_, made_;
  fs::path dir_;
};

// Agents 0-4 on h1 by the hosts file, 5-9 on h2 by the scenario's `host` fields.
TEST_F(MultiHost, ChannelAndTwoAgentHostsRunTheEpisodeOfTheAllVirtualRun) {
  // The construction that keeps the run off the machine's interfaces: the swarm's addresses are
  // not the machine's, each host has lo and its veth only, the bridge its three ports only.
  EXPECT_EQ(run_command({"ip", "-o", "addr", "show"}).output.find("10.77.0."), std::string::npos);
  auto lines = [](const std::string& text) { return std::count(text.begin(), text.end(), '\n'); };
  for (const std::string& ns : hosts_)
    EXPECT_EQ(lines(run_command({"ip", "-n", ns, "-o", "link", "show"}).output), 2) << ns;
  EXPECT_EQ(lines(run_command({"ip", "-n", bridge_, "-o", "link", "show"}).output), 5);
  const auto run = launch_by_scenario(dir_ / "run");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  expect_no_process_left();
  const auto s = summary_of(dir_ / "run");
  EXPECT_TRUE(s.converged());
  EXPECT_EQ(s.lost_nodes_size(), 0);
  EXPECT_EQ(s.startup().dds_nodes(), 10);
  EXPECT_EQ(s.startup().discovery(), "server");
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(s.nodes(i).kind(), "process") << i;
    EXPECT_EQ(s.nodes(i).status(), "ok") << i;
    EXPECT_GT(s.nodes(i).rounds(), 0) << i;
    // The agents' logs, collected through the prefix command, are in the run's logs.
    EXPECT_NE(read_file(dir_ / "run" / "logs" / ("agent_" + std::to_string(i) + ".log")).size(), 0u)
        << i;
  }
  const std::string where = read_file(dir_ / "run" / "logs" / "hosts.txt");
  EXPECT_NE(where.find("channel ground 10.77.0.1\n"), std::string::npos) << where;
  EXPECT_NE(where.find("agent 4 h1 10.77.0.2\n"), std::string::npos) << where;
  EXPECT_NE(where.find("agent 5 h2 10.77.0.3\n"), std::string::npos) << where;
  // The swarm's traffic crossed the bridge: every host sent and received on its veth.
  for (size_t h = 0; h < hosts_.size(); ++h) {
    EXPECT_GT(counter(h, "tx_packets"), 100) << hosts_[h];
    EXPECT_GT(counter(h, "rx_packets"), 100) << hosts_[h];
  }

  auto ref = run_command({kBin + "/tacc_channel", "--scenario", kSar, "--nodes", "virtual",
                          "--quiet", "--out", (dir_ / "reference").string()});
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  EXPECT_EQ(read_file(dir_ / "run" / "frames.csv"), read_file(dir_ / "reference" / "frames.csv"));
}

// --hosts is secured by default. With DDS Security the star is unicast simple discovery
// (agent/dds/discovery.hpp), on the same addresses; the security directory is kept in the run's
// output directory on the launcher's machine, which the namespaces share.
TEST_F(MultiHost, ASecuredRunAcrossTheHostsIsTheSameEpisode) {
  const auto run = launch(dir_ / "secured");  // no --security: on by default with --hosts
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(fs::exists(dir_ / "secured" / "security" / "permissions_node_0.p7s"));
  expect_no_process_left();
  const auto s = summary_of(dir_ / "secured");
  EXPECT_EQ(s.startup().discovery(), "unicast-star");
  EXPECT_EQ(s.lost_nodes_size(), 0);
  EXPECT_EQ(s.startup().dds_nodes(), 10);
  auto ref = run_command({kBin + "/tacc_channel", "--scenario", kSar, "--nodes", "virtual",
                          "--quiet", "--out", (dir_ / "reference").string()});
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  EXPECT_EQ(read_file(dir_ / "secured" / "frames.csv"),
            read_file(dir_ / "reference" / "frames.csv"));
  for (size_t h = 0; h < hosts_.size(); ++h) EXPECT_GT(counter(h, "tx_packets"), 100) << hosts_[h];
}

TEST_F(MultiHost, AnAgentKilledOnItsHostIsNamedAndTheOthersConverge) {
  const fs::path out = dir_ / "kill";
  tacc::testing::ProcessRun run{};
  std::atomic<bool> ended{false};
  std::thread runner([&] {
    run = launch(out, {"--frames", "4000"});
    ended = true;
  });
  // Agent 3 runs on host h1: `ip netns exec` execs it, so the pid the launcher wrote is the agent.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  pid_t victim = 0;
  while (std::chrono::steady_clock::now() < deadline && !ended) {
    if (read_file(out / "logs" / "agent_3.log").find("started") != std::string::npos) {
      const auto pids = tacc::testing::launched_pids(out);  // channel, then agents 0..9
      if (pids.size() == 11) victim = pids[4];
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (victim == 0) {
    runner.join();
    FAIL() << "agent 3 never started: " << run.output;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_NE(run_command({"ip", "netns", "pids", hosts_[1]}).output.find(std::to_string(victim)),
            std::string::npos)
      << "agent 3 is not in " << hosts_[1];
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  runner.join();
  EXPECT_EQ(run.exit_code, 0) << run.output;
  expect_no_process_left();
  const auto s = summary_of(out);
  ASSERT_EQ(s.lost_nodes_size(), 1);
  EXPECT_EQ(s.lost_nodes(0), 3);
  EXPECT_EQ(s.nodes(3).status(), "down");
  EXPECT_TRUE(s.converged());
  for (int i = 0; i < 10; ++i) {
    if (i == 3) continue;
    EXPECT_EQ(s.nodes(i).status(), "ok") << i;
  }
}

// A long realtime run on the three hosts, returned once every agent has started its episode.
tacc::Result<tacc::launch::Process> start_long_run(const fs::path& hosts, const fs::path& out) {
  return tacc::testing::start_when_agents_started(
      {kBin + "/tacc_launch", "--scenario", kSar, "--hosts", hosts.string(), "--out", out.string(),
       "--clock", "realtime", "--frames", "100000", "--quiet", "--security", "off"},
      out, 10);
}

TEST_F(MultiHost, CtrlCAndADeadChannelTearEveryHostDown) {
  auto launcher = start_long_run(dir_ / "hosts.json", dir_ / "interrupted");
  ASSERT_TRUE(launcher) << launcher.error().message;
  EXPECT_NE(run_command({"ip", "netns", "pids", hosts_[2]}).output, "");  // agents 5-9 run there
  ASSERT_EQ(kill(launcher->pid(), SIGINT), 0);
  EXPECT_EQ(launcher->wait().exit_code(), 130);
  expect_no_process_left();

  const fs::path out = dir_ / "channel_killed";
  launcher = start_long_run(dir_ / "hosts.json", out);
  ASSERT_TRUE(launcher) << launcher.error().message;
  const auto pids = tacc::testing::launched_pids(out);
  ASSERT_EQ(pids.size(), 11u);
  EXPECT_NE(run_command({"ip", "netns", "pids", hosts_[0]}).output.find(std::to_string(pids[0])),
            std::string::npos);
  ASSERT_EQ(kill(pids[0], SIGKILL), 0);  // the channel, on its host
  EXPECT_EQ(launcher->wait().exit_code(), 1);
  expect_no_process_left();
}

// tacc_trainer --mode dds --swarms 2 --hosts: the trainer (each swarm's channel is inside it)
// runs on the channel host, each swarm on its DDS domain with its discovery server at
// 10.77.0.1:7100+D. Secured by default, as tacc_launch --hosts, with a hosts file that places
// every swarm alike (agents 0-1 on h1, 2-3 on h2); then --security off with a host per swarm
// (`swarms`: swarm 0 on h1, swarm 1 on h2). Both train as the in-process run with the same
// seeds, row for row and weight for weight, with no experience lost.
TEST_F(MultiHost, TwoSwarmsOnTheHostsTrainAsTheInProcessRun) {
  const fs::path small = dir_ / "sar_4uav_8tasks.json";
  ASSERT_NO_FATAL_FAILURE(tacc::testing::write_small_sar(small));
  std::ofstream(dir_ / "trainer_hosts.json") << R"({"hosts": [
  {"name": "ground", "address": "10.77.0.1", "channel": true},
  {"name": "h1", "address": "10.77.0.2", "prefix": ["ip", "netns", "exec", ")" << hosts_[1]
                                               << R"("], "agents": [0, 1]},
  {"name": "h2", "address": "10.77.0.3", "prefix": ["ip", "netns", "exec", ")" << hosts_[2]
                                               << R"("], "agents": [2, 3]}]})";
  std::ofstream(dir_ / "trainer_hosts_per_swarm.json") << R"({"hosts": [
  {"name": "ground", "address": "10.77.0.1", "channel": true},
  {"name": "h1", "address": "10.77.0.2", "prefix": ["ip", "netns", "exec", ")" << hosts_[1]
                                               << R"("], "agents": [0, 1, 2, 3], "swarms": [0]},
  {"name": "h2", "address": "10.77.0.3", "prefix": ["ip", "netns", "exec", ")" << hosts_[2]
                                               << R"("], "agents": [0, 1, 2, 3], "swarms": [1]}]})";
  const Argv common{kBin + "/tacc_trainer", "--scenario", small.string(), "--iterations", "2",
                    "--episodes-per-iteration", "4", "--seed", "7", "--quiet"};
  const fs::path local = dir_ / "inprocess";
  auto r0 = run_command(tacc::testing::with(common, {"--out", local.string()}));
  ASSERT_EQ(r0.exit_code, 0) << r0.output;
  const auto expected = tacc::testing::rows_without_clocks(local / "training.csv");
  ASSERT_EQ(expected.size(), 3u);
  auto reference = tacc::trainer::Checkpoint::load(local / "checkpoint.pb");
  ASSERT_TRUE(reference) << reference.error().message;
  for (const bool secured : {true, false}) {
    const fs::path out = dir_ / (secured ? "secured" : "unsecured");
    Argv argv{"ip", "netns", "exec", hosts_[0]};
    argv = tacc::testing::with(argv, common);
    const fs::path hosts_file =
        dir_ / (secured ? "trainer_hosts.json" : "trainer_hosts_per_swarm.json");
    argv = tacc::testing::with(
        argv, {"--mode", "dds", "--swarms", "2", "--hosts", hosts_file.string(), "--out",
               out.string()});
    if (!secured) argv = tacc::testing::with(argv, {"--security", "off"});
    const long h1_sent = counter(1, "tx_packets"), h2_sent = counter(2, "tx_packets");
    auto r = run_command(argv);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    expect_no_process_left();
    EXPECT_NE(r.output.find("; 0 gaps, 0 missing, 0 repeats, 0 invalid (2 swarms)"),
              std::string::npos)
        << r.output;
    for (int s = 0; s < 2; ++s) {
      const fs::path logs = out / "logs" / ("swarm_" + std::to_string(s));
      EXPECT_NE(r.output.find("tacc_trainer: swarm " + std::to_string(s) + ": 4 agent processes"),
                std::string::npos)
          << r.output;
      EXPECT_EQ(fs::exists(logs / "security" / "permissions_node_0.p7s"), secured) << logs;
      const std::string where = read_file(logs / "hosts.txt");
      const std::string h = !secured && s == 1 ? "h2 10.77.0.3" : "h1 10.77.0.2";
      const std::string h23 = secured ? "h2 10.77.0.3" : h;
      EXPECT_EQ(where, "channel ground 10.77.0.1\nagent 0 " + h + "\nagent 1 " + h +
                           "\nagent 2 " + h23 + "\nagent 3 " + h23 + "\n");
      // The agents' logs (empty: they run --quiet), through the prefix command.
      EXPECT_TRUE(fs::exists(logs / "agent_3.log")) << logs;
    }
    EXPECT_EQ(r.output.find("DDS Security on") != std::string::npos, secured) << r.output;
    // The experience crossed the bridge from both agent hosts.
    EXPECT_GT(counter(1, "tx_packets") - h1_sent, 100);
    EXPECT_GT(counter(2, "tx_packets") - h2_sent, 100);
    const auto swarm_rows = tacc::testing::csv_lines(read_file(out / "swarms.csv"));
    ASSERT_EQ(swarm_rows.size(), 5u) << read_file(out / "swarms.csv");
    for (size_t i = 1; i < swarm_rows.size(); ++i)
      EXPECT_EQ(swarm_rows[i].substr(swarm_rows[i].size() - 8), ",0,0,0,0") << swarm_rows[i];
    EXPECT_EQ(tacc::testing::rows_without_clocks(out / "training.csv"), expected) << out;
    tacc::testing::expect_same_learner(out, *reference);
  }
}

// Without namespaces: a bad hosts file stops tacc_trainer --mode dds before any agent starts.
TEST(MultiHostFlags, ABadHostsFileForTheTrainerIsRefusedNamingTheFileAndTheEntry) {
  const fs::path dir =
      fs::temp_directory_path() / ("tacc_multi_host_trainer_flags_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string hosts = (dir / "hosts.json").string();
  const auto trainer = [&](const Argv& more) {
    return run_command(tacc::testing::with(
        {kBin + "/tacc_trainer", "--scenario", kSar, "--iterations", "1", "--out",
         (dir / "run").string(), "--force"},
        more));
  };
  const std::vector<std::pair<std::string, std::string>> cases{
      {R"({"hosts": [{"name": "a", "address": "10.77.0.1", "channel": true},
                     {"name": "b", "address": "10.77.0.2", "agents": [12]}]})",
       "--hosts: " + hosts + ": hosts[1] (b).agents: must list agent indices 0 to 9"},
      {R"({"hosts": [{"name": "g", "address": "127.0.0.1", "channel": true}]})",
       "--hosts: " + hosts + ": hosts[0] (g).address: 127.0.0.1 is loopback"},
      {R"({"hosts": [{"name": "b", "address": "10.77.0.2", "agents": [0]},
                     {"name": "g", "address": "10.77.0.1", "channel": true,
                      "prefix": ["ip", "netns", "exec", "x"]}]})",
       "--hosts: " + hosts +
           ": hosts[1] (g): the channel host is where tacc_trainer runs (each swarm's channel is "
           "inside it), so it has no prefix"},
      {R"({"hosts": [{"name": "g", "address": "10.77.0.1", "channel": true},
                     {"name": "b", "address": "10.77.0.2", "agents": [0], "swarms": [0, 2]}]})",
       "--hosts: " + hosts +
           ": hosts[1] (b).swarms: swarm 2 is not one of the run's (--swarms 2: 0 to 1)"},
      // 10.77.0.1 exists only inside the namespaces of the tests above, never on this machine.
      {R"({"hosts": [{"name": "g", "address": "10.77.0.1", "channel": true}]})",
       "--hosts: " + hosts +
           ": hosts[0] (g): the channel host is where tacc_trainer runs, but 10.77.0.1 is not an "
           "address of this machine"}};
  for (const auto& [text, message] : cases) {
    std::ofstream(hosts) << text;
    auto r = trainer({"--mode", "dds", "--swarms", "2", "--hosts", hosts});
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("tacc_trainer: " + message), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "run" / "logs" / "agent_0.log")) << text;
  }
  auto r = trainer({"--mode", "dds", "--hosts", (dir / "none.json").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--hosts: " + (dir / "none.json").string() + ": cannot be read"),
            std::string::npos)
      << r.output;
  // tacc_launch runs one swarm: a hosts file with `swarms` is the trainer's.
  std::ofstream(hosts) << R"({"hosts": [{"name": "g", "address": "10.77.0.1", "channel": true},
                     {"name": "b", "address": "10.77.0.2", "agents": [0], "swarms": [0]}]})";
  r = run_command({kBin + "/tacc_launch", "--scenario", kSar, "--hosts", hosts, "--out",
                   (dir / "launch").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--hosts: " + hosts +
                          ": hosts[1] (b).swarms: for tacc_trainer --swarms (tacc_launch runs one "
                          "swarm)"),
            std::string::npos)
      << r.output;
  r = trainer({"--hosts", hosts});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--hosts is for --mode dds"), std::string::npos) << r.output;
  r = trainer({"--mode", "dds", "--hosts", hosts, "--profile",
               std::string(TACC_SOURCE_DIR) + "/launch/dds/tacc_profiles.xml"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--hosts: not with --profile"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// Without namespaces: a bad hosts file stops the launcher before any process starts.
TEST(MultiHostFlags, ABadHostsFileIsRefusedWithExitCode2NamingTheProblem) {
  const fs::path dir =
      fs::temp_directory_path() / ("tacc_multi_host_flags_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "hosts.json")
      << R"({"hosts": [{"name": "a", "address": "10.77.0.1", "channel": true},
                       {"name": "b", "address": "10.77.0.2", "agents": [12]}]})";
  auto r = run_command({kBin + "/tacc_launch", "--scenario", kSar, "--hosts",
                        (dir / "hosts.json").string(), "--out", (dir / "run").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("hosts[1] (b).agents: must list agent indices 0 to 9"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "run" / "logs" / "pids.txt"));
  r = run_command({kBin + "/tacc_launch", "--scenario", kSar, "--hosts",
                   (dir / "hosts.json").string(), "--profile",
                   std::string(TACC_SOURCE_DIR) + "/launch/dds/tacc_profiles.xml", "--out",
                   (dir / "run").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--hosts: not with --profile"), std::string::npos) << r.output;
  std::ofstream(dir / "hosts.json")
      << R"({"hosts": [{"name": "a", "address": "10.77.0.1", "channel": true,
                        "prefix": ["no-such-tacc-prefix", "x"]}]})";
  r = run_command({kBin + "/tacc_launch", "--scenario", kSar, "--hosts",
                   (dir / "hosts.json").string(), "--out", (dir / "run").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("host a's prefix: no-such-tacc-prefix: not found in PATH"),
            std::string::npos)
      << r.output;
  fs::remove_all(dir);
}

}  // namespace
