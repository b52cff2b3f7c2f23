// Start-up that scales (issue 13, point 4): tacc_launch with its defaults starting a hundred agent
// processes that all connect (the channel serves their discovery) and run the episode the virtual
// nodes run; a launch that cannot connect every node says so and exits 1; and the discovery star
// sends nothing off loopback and no multicast at all, checked in a network namespace of the test's
// own with a second interface (needs root, like RemoteNode; skipped otherwise).
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "idl/run_summary.pb.h"
#include "tests/integration/big_swarm.hpp"
#include "tests/integration/process_util.hpp"

namespace {

namespace fs = std::filesystem;
using tacc::testing::kBin;
using tacc::testing::kSar;
using tacc::testing::read_file;
using tacc::testing::run_command;
using Argv = std::vector<std::string>;

using tacc::testing::summary_of;

// Runs `argv` with a timeout of its own (the hundred-process run takes longer than the other
// integration tests' commands).
tacc::testing::ProcessRun run_long(const Argv& argv, std::chrono::seconds timeout) {
  tacc::launch::ProcessOptions o;
  o.merge_stderr = true;
  o.timeout = timeout;
  auto r = tacc::launch::run_process(argv, o);
  if (!r) return {-1, r.error().message};
  return {r->exit_code(), r->out + (r->timed_out ? "\n[" + r->describe() + "]\n" : "")};
}

class Startup : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tacc_startup_test_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    shm_before_ = tacc::testing::dds_shm_snapshot();
  }
  void TearDown() override {
    for (const auto& d : launched_)
      for (pid_t pid : tacc::testing::launched_pids(d)) {
        EXPECT_FALSE(tacc::testing::alive(pid)) << "stray process " << pid << " of " << d;
        if (tacc::testing::alive(pid)) kill(pid, SIGKILL);
      }
    for (const auto& e : tacc::testing::dds_shm_left(shm_before_))
      ADD_FAILURE() << "/dev/shm/" << e << " left";
    fs::remove_all(dir_);
  }
  fs::path dir_;
  std::vector<fs::path> launched_;
  std::set<std::string> shm_before_;
};

// 100 UAVs, 200 tasks, regions as in swarm_30uav. Seed 2 converges at frame 1004 (virtual nodes),
// so 1100 frames hold the whole allocation.
TEST_F(Startup, HundredAgentProcessesAllStartAndRunTheVirtualNodesEpisode) {
  auto scenario = tacc::testing::write_big_swarm(TACC_SOURCE_DIR, 100, 200, dir_ / "swarm.json");
  ASSERT_TRUE(scenario) << scenario.error().message;
  const Argv common{"--scenario", scenario->string(), "--seed", "2", "--frames", "1100"};
  auto ref = run_command(tacc::testing::with(
      {kBin + "/tacc_channel", "--nodes", "virtual", "--quiet", "--out", (dir_ / "ref").string()},
      common));
  ASSERT_EQ(ref.exit_code, 0) << ref.output;

  launched_.push_back(dir_ / "process");
  auto r = run_long(tacc::testing::with({kBin + "/tacc_launch", "--out",
                                         (dir_ / "process").string(), "--nodes", "process"},
                                        common),
                    std::chrono::seconds(280));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = summary_of(dir_ / "process");
  EXPECT_TRUE(s.valid()) << r.output;
  EXPECT_EQ(s.never_connected_size(), 0);
  EXPECT_EQ(s.lost_nodes_size(), 0);
  EXPECT_TRUE(s.converged());
  EXPECT_EQ(s.metrics().conflict_ratio(), 0.0);
  EXPECT_EQ(s.startup().discovery(), "server");
  EXPECT_EQ(s.startup().dds_nodes(), 100);
  EXPECT_GT(s.startup_s(), 0.0);
  EXPECT_GE(s.startup_s(), s.startup().connected_s());
  EXPECT_EQ(s.startup_s(), s.startup().ready_s());
  EXPECT_NE(
      r.output.find("tacc_launch: start-up: 100 DDS nodes (server discovery) connected after "),
      std::string::npos)
      << r.output;
  EXPECT_EQ(tacc::testing::launched_pids(dir_ / "process").size(), 101u);
  EXPECT_EQ(read_file(dir_ / "process" / "frames.csv"), read_file(dir_ / "ref" / "frames.csv"));
}

TEST_F(Startup, ALaunchThatCannotConnectEveryNodeSaysSoAndExits1) {
  // Node 9 is remote: nobody starts it, so it never connects; the other nine run the episode.
  std::string json = read_file(kSar);
  const auto at = json.rfind("\"capacity\"");
  ASSERT_NE(at, std::string::npos);
  json.insert(at, "\"node\": \"remote\", ");
  const fs::path scenario = dir_ / "sar_remote.json";
  std::ofstream(scenario) << json;
  launched_.push_back(dir_ / "partial");
  auto r =
      run_command({kBin + "/tacc_launch", "--scenario", scenario.string(), "--nodes", "scenario",
                   "--discovery-timeout-s", "2", "--out", (dir_ / "partial").string()});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("tacc_launch: the swarm did not start: node 9 never connected (1 of 10 "
                          "nodes; see "),
            std::string::npos)
      << r.output;
  const auto s = summary_of(dir_ / "partial");
  EXPECT_FALSE(s.valid());
  ASSERT_EQ(s.never_connected_size(), 1);
  EXPECT_EQ(s.never_connected(0), 9);
  EXPECT_EQ(s.startup().dds_nodes(), 10);
  EXPECT_GE(s.startup().connected_s(), 2.0);  // it waited the discovery timeout for node 9
}

// A network namespace with loopback and one other interface (a veth to a second namespace), where
// nothing else runs: every packet its interfaces count is the run's.
class StartupNetwork : public Startup {
 protected:
  void SetUp() override {
    Startup::SetUp();
    if (geteuid() != 0) GTEST_SKIP() << "network namespaces need root";
    if (run_command({"ip", "netns", "list"}).exit_code != 0) GTEST_SKIP() << "no 'ip netns' here";
    const std::string tag = std::to_string(getpid());
    ns_ = "tacc_net_" + tag;
    peer_ = "tacc_peer_" + tag;
    if (auto r = run_command({"ip", "netns", "add", ns_}); r.exit_code != 0) {
      ns_.clear();
      GTEST_SKIP() << "cannot create network namespaces here: " << r.output;
    }
    if (auto r = run_command({"ip", "netns", "exec", ns_, "true"}); r.exit_code != 0) {
      run_command({"ip", "netns", "del", ns_});
      ns_.clear();
      GTEST_SKIP() << "cannot enter network namespaces here: " << r.output;
    }
    const int k = static_cast<int>(getpid() % 200) + 20;
    veth_ = "tsv" + std::to_string(getpid() % 100000);
    const std::string peer_end = "tsp" + std::to_string(getpid() % 100000);
    for (const Argv& cmd : std::vector<Argv>{
             {"ip", "netns", "add", peer_},
             // No IPv6 in the run's namespace: its router solicitations would count as traffic.
             {"ip", "netns", "exec", ns_, "sysctl", "-qw", "net.ipv6.conf.all.disable_ipv6=1"},
             {"ip", "netns", "exec", ns_, "sysctl", "-qw", "net.ipv6.conf.default.disable_ipv6=1"},
             {"ip", "link", "add", veth_, "type", "veth", "peer", "name", peer_end},
             {"ip", "link", "set", veth_, "netns", ns_},
             {"ip", "link", "set", peer_end, "netns", peer_},
             {"ip", "-n", ns_, "addr", "add", "10.215." + std::to_string(k) + ".1/24", "dev",
              veth_},
             {"ip", "-n", ns_, "link", "set", veth_, "up"},
             {"ip", "-n", peer_, "link", "set", peer_end, "up"},
             {"ip", "-n", ns_, "link", "set", "lo", "up"}}) {
      auto r = run_command(cmd);
      ASSERT_EQ(r.exit_code, 0) << tacc::testing::command_line(cmd) << ": " << r.output;
    }
  }
  void TearDown() override {
    if (!ns_.empty()) {
      for (const std::string& ns : {ns_, peer_}) {
        std::stringstream pids(run_command({"ip", "netns", "pids", ns}).output);
        for (long pid; pids >> pid;) kill(static_cast<pid_t>(pid), SIGKILL);
        run_command({"ip", "netns", "del", ns});
      }
    }
    Startup::TearDown();
  }
  struct Counters {
    long veth_tx = 0, lo_tx = 0, lo_tx_bytes = 0, multicast_out = 0;
  };
  long read_number(const std::string& path) {
    auto r = run_command({"ip", "netns", "exec", ns_, "cat", path});
    return r.exit_code == 0 ? std::stol(r.output) : -1;
  }
  // IpExt OutMcastPkts of /proc/net/netstat: multicast datagrams sent, loopback included.
  long multicast_out() {
    const std::string snmp =
        run_command({"ip", "netns", "exec", ns_, "cat", "/proc/net/netstat"}).output;
    std::stringstream in(snmp);
    std::vector<std::string> header, values;
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("IpExt:", 0) != 0) continue;
      std::stringstream cells(line);
      std::vector<std::string>& into = header.empty() ? header : values;
      for (std::string c; cells >> c;) into.push_back(c);
    }
    for (size_t i = 0; i < header.size() && i < values.size(); ++i)
      if (header[i] == "OutMcastPkts") return std::stol(values[i]);
    return -1;
  }
  Counters counters() {
    return {read_number("/sys/class/net/" + veth_ + "/statistics/tx_packets"),
            read_number("/sys/class/net/lo/statistics/tx_packets"),
            read_number("/sys/class/net/lo/statistics/tx_bytes"), multicast_out()};
  }
  // A 10-process run of the SAR scenario inside the namespace, with TACC_DDS_DISCOVERY=`mode`,
  // TACC_DDS_TRANSPORT=`transport` and tacc_launch --security `security`.
  Counters run_in_namespace(const std::string& name, const std::string& mode,
                            const std::string& security = "off",
                            const std::string& transport = "udp") {
    const Counters before = counters();
    launched_.push_back(dir_ / name);
    auto r = run_command({"ip", "netns", "exec", ns_, "env", "TACC_DDS_DISCOVERY=" + mode,
                          "TACC_DDS_TRANSPORT=" + transport, kBin + "/tacc_launch", "--scenario", kSar, "--quiet", "--out",
                          (dir_ / name).string(), "--security", security});
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(summary_of(dir_ / name).startup().discovery(),
              mode != "server" ? "profile" : security == "on" ? "unicast-star" : "server");
    const Counters after = counters();
    return {after.veth_tx - before.veth_tx, after.lo_tx - before.lo_tx,
            after.lo_tx_bytes - before.lo_tx_bytes, after.multicast_out - before.multicast_out};
  }
  std::string ns_, peer_, veth_;
};

TEST_F(StartupNetwork, TheDiscoveryServerRunSendsNothingOffLoopbackAndNoMulticast) {
  ASSERT_GE(counters().multicast_out, 0) << "no IpExt OutMcastPkts in /proc/net/netstat";
  const Counters star = run_in_namespace("star", "server");
  EXPECT_EQ(star.veth_tx, 0);
  EXPECT_GT(star.lo_tx, 1000);  // the whole run went over loopback
  EXPECT_EQ(star.multicast_out, 0);
  // With shared memory (TACC_DDS_TRANSPORT=shm) discovery goes over UDP loopback, the frames
  // through shared memory: still nothing else.
  const Counters shm = run_in_namespace("star_shm", "server", "off", "shm");
  EXPECT_EQ(shm.veth_tx, 0);
  EXPECT_GT(shm.lo_tx, 50);
  // Bytes, not packets: what is left on loopback is discovery's small periodic messages, whose
  // number grows with the run's wall time. Measured in 25 runs beside a -j2 integration run:
  // 460-770 packets, 133-248 kB, against the UDP run's 2000-2400 packets, 840-970 kB. The packet
  // ratio fell to 2.7 (a 3x bound on it failed in CI); the byte ratio stayed above 3.5.
  EXPECT_GT(star.lo_tx_bytes, 2 * shm.lo_tx_bytes)
      << "UDP run " << star.lo_tx << " packets, shared-memory run " << shm.lo_tx;
  EXPECT_EQ(shm.multicast_out, 0);
  // And multicast: Fast DDS's simple discovery announces itself on loopback multicast (and on
  // nothing else either).
  const Counters simple = run_in_namespace("simple", "simple");
  EXPECT_EQ(simple.veth_tx, 0);
  EXPECT_GT(simple.lo_tx, 1000);
  EXPECT_GT(simple.multicast_out, 0);
}

// With DDS Security the star is simple discovery over unicast (agent/dds/discovery.hpp): still
// nothing off loopback and no multicast.
TEST_F(StartupNetwork, TheSecuredStarSendsNothingOffLoopbackAndNoMulticast) {
  ASSERT_GE(counters().multicast_out, 0) << "no IpExt OutMcastPkts in /proc/net/netstat";
  const Counters secured = run_in_namespace("secured", "server", "on");
  EXPECT_EQ(secured.veth_tx, 0);
  EXPECT_GT(secured.lo_tx, 1000);
  EXPECT_EQ(secured.multicast_out, 0);
}

}  // namespace
