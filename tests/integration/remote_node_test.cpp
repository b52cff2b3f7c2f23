// A remote node: a tacc_agent on "another host", here a network namespace this test creates
// (joined to the channel's namespace by a veth pair), reaching the channel over UDP unicast with
// the profiles a multi-host user would write (launch/dds/remote_example.xml). Nothing leaves the
// test's own namespaces. Needs root (CI runs as root); skipped otherwise.
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "idl/run_summary.pb.h"
#include "tests/integration/process_util.hpp"

namespace {

namespace fs = std::filesystem;
using tacc::testing::read_file;
using tacc::testing::run_command;
using Argv = std::vector<std::string>;

using tacc::testing::kBin;
using tacc::testing::kSar;
const std::string kExample = std::string(TACC_SOURCE_DIR) + "/launch/dds/remote_example.xml";

class RemoteNode : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "network namespaces need root";
    if (run_command({"ip", "netns", "list"}).exit_code != 0) GTEST_SKIP() << "no 'ip netns' here";
    const int k = static_cast<int>(getpid() % 200) + 20;
    tag_ = std::to_string(getpid());
    ns_a_ = "tacc_ch_" + tag_;
    ns_b_ = "tacc_ag_" + tag_;
    addr_a_ = "10.213." + std::to_string(k) + ".1";
    addr_b_ = "10.213." + std::to_string(k) + ".2";
    const std::string va = "tva" + std::to_string(getpid() % 100000),
                      vb = "tvb" + std::to_string(getpid() % 100000);
    if (auto r = run_command({"ip", "netns", "add", ns_a_}); r.exit_code != 0) {
      ns_a_.clear();
      GTEST_SKIP() << "cannot create network namespaces here: " << r.output;
    }
    // Inside a chroot `ip netns add` works but entering the namespace does not (ip remounts /).
    if (auto r = run_command({"ip", "netns", "exec", ns_a_, "true"}); r.exit_code != 0) {
      run_command({"ip", "netns", "del", ns_a_});
      ns_a_.clear();
      GTEST_SKIP() << "cannot enter network namespaces here: " << r.output;
    }
    for (const Argv& cmd :
         std::vector<Argv>{{"ip", "netns", "add", ns_b_},
                           {"ip", "link", "add", va, "type", "veth", "peer", "name", vb},
                           {"ip", "link", "set", va, "netns", ns_a_},
                           {"ip", "link", "set", vb, "netns", ns_b_},
                           {"ip", "-n", ns_a_, "addr", "add", addr_a_ + "/24", "dev", va},
                           {"ip", "-n", ns_b_, "addr", "add", addr_b_ + "/24", "dev", vb},
                           {"ip", "-n", ns_a_, "link", "set", va, "up"},
                           {"ip", "-n", ns_b_, "link", "set", vb, "up"},
                           {"ip", "-n", ns_a_, "link", "set", "lo", "up"},
                           {"ip", "-n", ns_b_, "link", "set", "lo", "up"}}) {
      auto r = run_command(cmd);
      ASSERT_EQ(r.exit_code, 0) << tacc::testing::command_line(cmd) << ": " << r.output;
    }
    dir_ = fs::temp_directory_path() / ("tacc_remote_test_" + tag_);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (ns_a_.empty()) return;
    for (const std::string& ns : {ns_a_, ns_b_}) {  // whatever still runs inside
      std::stringstream pids(run_command({"ip", "netns", "pids", ns}).output);
      for (long pid; pids >> pid;) kill(static_cast<pid_t>(pid), SIGKILL);
    }
    run_command({"ip", "netns", "del", ns_a_});
    run_command({"ip", "netns", "del", ns_b_});
    fs::remove_all(dir_);
  }
  // The example profile with this host's and its peer's addresses filled in.
  fs::path profile(const std::string& name, const std::string& self, const std::string& peer) {
    std::string xml = read_file(kExample);
    xml = std::regex_replace(xml, std::regex(">THIS_HOST_ADDRESS<"), ">" + self + "<");
    xml = std::regex_replace(xml, std::regex(">PEER_ADDRESS<"), ">" + peer + "<");
    const fs::path p = dir_ / name;
    std::ofstream(p) << xml;
    return p;
  }
  std::string tag_, ns_a_, ns_b_, addr_a_, addr_b_;
  fs::path dir_;
};

TEST_F(RemoteNode, AgentInAnotherNamespaceJoinsTheSwarmOverUnicast) {
  // Agents 0-8 virtual inside the channel, agent 9 remote.
  std::string json = read_file(kSar);
  size_t at = 0;
  for (int a = 0; a < 10; ++a) {
    at = json.find("\"capacity\"", at);
    ASSERT_NE(at, std::string::npos);
    json.insert(at, std::string("\"node\": \"") + (a == 9 ? "remote" : "virtual") + "\", ");
    at += 20;
  }
  const fs::path scenario = dir_ / "sar_remote.json";
  std::ofstream(scenario) << json;
  const auto ch_profile = profile("channel.xml", addr_a_, addr_b_);
  const auto ag_profile = profile("agent.xml", addr_b_, addr_a_);

  tacc::testing::ProcessRun channel{}, agent{};
  std::thread tc([&] {
    channel = run_command({"ip",
                           "netns",
                           "exec",
                           ns_a_,
                           kBin + "/tacc_channel",
                           "--scenario",
                           scenario.string(),
                           "--nodes",
                           "scenario",
                           "--profile",
                           ch_profile.string(),
                           "--domain",
                           "3",
                           "--run-id",
                           "77",
                           "--quiet",
                           "--discovery-timeout-s",
                           "30",
                           "--out",
                           (dir_ / "run").string()});
  });
  std::thread ta([&] {
    agent = run_command({"ip", "netns", "exec", ns_b_, kBin + "/tacc_agent", "--node", "9",
                         "--scenario", scenario.string(), "--profile", ag_profile.string(),
                         "--domain", "3", "--run-id", "77", "--timeout-s", "30"});
  });
  tc.join();
  ta.join();
  ASSERT_EQ(channel.exit_code, 0) << channel.output;
  ASSERT_EQ(agent.exit_code, 0) << agent.output;
  tacc::idl::RunSummary s;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(read_file(dir_ / "run" / "summary.json"), &s)
          .ok());
  EXPECT_TRUE(s.converged());
  EXPECT_EQ(s.lost_nodes_size(), 0);
  EXPECT_EQ(s.nodes(9).kind(), "remote");
  EXPECT_EQ(s.nodes(9).status(), "ok");
  EXPECT_GT(s.nodes(9).rounds(), 0);
  EXPECT_EQ(s.nodes(0).kind(), "virtual");

  // The same episode with every node virtual gives the same frames.
  auto ref = run_command({kBin + "/tacc_channel", "--scenario", kSar, "--nodes", "virtual",
                          "--quiet", "--out", (dir_ / "reference").string()});
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  EXPECT_EQ(read_file(dir_ / "run" / "frames.csv"), read_file(dir_ / "reference" / "frames.csv"));

  // The default loopback profile cannot reach across: the channel alone, remote node absent.
  auto lonely = run_command(
      {"ip",         "netns",           "exec",    ns_a_,      kBin + "/tacc_channel",
       "--scenario", scenario.string(), "--nodes", "scenario", "--domain",
       "3",          "--run-id",        "78",      "--quiet",  "--discovery-timeout-s",
       "1",          "--frames",        "5",       "--out",    (dir_ / "lonely").string()});
  EXPECT_EQ(lonely.exit_code, 0) << lonely.output;
  EXPECT_NE(lonely.output.find("nodes not connected"), std::string::npos) << lonely.output;
}

}  // namespace
