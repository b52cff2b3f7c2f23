// The hosts file of a multi-host run: what it assigns where, and a clear error for each way it
// can be wrong.
#include "launch/run/hosts_file.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace tacc::launch {
namespace {

using agent::NodeKind;
const std::vector<NodeKind> kFourProcesses(4, NodeKind::kProcess);

std::string error_of(const std::string& text, const std::vector<NodeKind>& kinds = kFourProcesses) {
  auto r = parse_hosts_file("h.json", text, kinds);
  EXPECT_FALSE(r.ok()) << text;
  if (r.ok()) return "";
  EXPECT_EQ(r.error().code, Code::kInvalidArgument);
  EXPECT_EQ(r.error().message.rfind("--hosts: h.json: ", 0), 0u) << r.error().message;
  return r.error().message;
}

TEST(HostsFile, AssignsListedAgentsToTheirHostsAndTheRestToTheChannelHost) {
  auto r = parse_hosts_file("h.json", R"({"hosts": [
      {"name": "ground", "address": "10.77.0.1", "channel": true},
      {"name": "b1", "address": "10.77.0.2", "prefix": ["ssh", "board1"], "agents": [2, 0]},
      {"name": "b2", "address": "10.77.0.3", "prefix": ["ip", "netns", "exec", "h2"],
       "agents": [3], "bin_dir": "/opt/tacc/bin"}]})",
                            kFourProcesses);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->hosts.size(), 3u);
  EXPECT_EQ(r->channel_host, 0);
  EXPECT_TRUE(r->hosts[0].prefix.empty());
  EXPECT_EQ(r->hosts[1].prefix, (std::vector<std::string>{"ssh", "board1"}));
  EXPECT_EQ(r->hosts[1].agents, (std::vector<int>{0, 2}));
  EXPECT_EQ(r->hosts[2].bin_dir, "/opt/tacc/bin");
  EXPECT_EQ(r->host_of, (std::vector<int>{1, 0, 1, 2}));
}

// The command lines tacc_launch and tacc_trainer --hosts start an agent with: the host's prefix,
// env(1) with the run's variables only after a prefix, the host's bin_dir, the network flags.
TEST(HostsFile, RemoteAgentCommandsPutTheRunsVariablesAfterThePrefixOnly) {
  auto r = parse_hosts_file("h.json", R"({"hosts": [
      {"name": "ground", "address": "10.77.0.1", "channel": true, "agents": [1]},
      {"name": "b1", "address": "10.77.0.2", "prefix": ["ssh", "board1"], "agents": [0],
       "bin_dir": "/opt/tacc/bin"}]})",
                            kFourProcesses);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const auto env = env_after_prefix(7, 42, "/run/sec");
  EXPECT_EQ(env, (std::vector<std::string>{"env", "TACC_DDS_DOMAIN=7", "TACC_RUN_ID=42",
                                           "TACC_DDS_SECURITY=/run/sec"}));
  EXPECT_EQ(env_after_prefix(7, 42, "").size(), 3u);
  EXPECT_EQ(remote_agent_command(*r, 0, env, "/local/bin", {"--quiet"}),
            (std::vector<std::string>{"ssh", "board1", "env", "TACC_DDS_DOMAIN=7",
                                      "TACC_RUN_ID=42", "TACC_DDS_SECURITY=/run/sec",
                                      "/opt/tacc/bin/tacc_agent", "--node", "0", "--quiet",
                                      "--interface", "10.77.0.2", "--server", "10.77.0.1"}));
  EXPECT_EQ(remote_agent_command(*r, 1, env, "/local/bin", {}),
            (std::vector<std::string>{"/local/bin/tacc_agent", "--node", "1", "--interface",
                                      "10.77.0.1", "--server", "10.77.0.1"}));
}

// `swarms` (tacc_trainer --swarms K): a host per swarm; an agent on two hosts only for swarms
// apart; for_swarm(s) places swarm s.
TEST(HostsFile, AHostPerSwarmPlacesEachSwarmOnItsOwnHost) {
  auto r = parse_hosts_file("h.json", R"({"hosts": [
      {"name": "ground", "address": "10.77.0.1", "channel": true, "agents": [3]},
      {"name": "b1", "address": "10.77.0.2", "agents": [0, 1, 2], "swarms": [0, 2]},
      {"name": "b2", "address": "10.77.0.3", "agents": [0, 1], "swarms": [1]}]})",
                            kFourProcesses);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->hosts[1].swarms, (std::vector<int>{0, 2}));
  EXPECT_TRUE(r->hosts[0].swarms.empty());
  EXPECT_EQ(r->host_of, (std::vector<int>{0, 0, 0, 0}));  // the per-swarm hosts are not in it
  EXPECT_EQ(for_swarm(*r, 0).host_of, (std::vector<int>{1, 1, 1, 0}));
  EXPECT_EQ(for_swarm(*r, 1).host_of, (std::vector<int>{2, 2, 0, 0}));
  EXPECT_EQ(for_swarm(*r, 2).host_of, (std::vector<int>{1, 1, 1, 0}));
  EXPECT_EQ(first_swarms_key(*r), (std::pair<int, std::string>{1, "hosts[1] (b1).swarms"}));
  EXPECT_NE(error_of(R"({"hosts": [{"name": "g", "address": "10.77.0.1", "channel": true},
      {"name": "b1", "address": "10.77.0.2", "agents": [0], "swarms": [0, 1]},
      {"name": "b2", "address": "10.77.0.3", "agents": [0], "swarms": [1]}]})")
                .find("hosts[2] (b2).agents: agent 0 is also on host b1 for a swarm of both"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"hosts": [{"name": "g", "address": "10.77.0.1", "channel": true},
      {"name": "b1", "address": "10.77.0.2", "agents": [0]},
      {"name": "b2", "address": "10.77.0.3", "agents": [0], "swarms": [1]}]})")
                .find("hosts[2] (b2).agents: agent 0 is also on host b1 for a swarm of both"),
            std::string::npos);
  for (const char* bad : {"[]", "[-1]", "[0.5]", "\"0\"", "[\"a\"]"})
    EXPECT_NE(error_of(std::string(R"({"hosts": [{"name": "g", "address": "10.77.0.1",
        "channel": true, "swarms": )") + bad + "}]}")
                  .find("hosts[0] (g).swarms: must be a non-empty list of swarm indices"),
              std::string::npos)
        << bad;
  EXPECT_NE(error_of(R"({"hosts": [{"name": "g", "address": "10.77.0.1", "channel": true,
      "agents": [1, 1]}]})")
                .find("hosts[0] (g).agents: lists agent 1 twice"),
            std::string::npos);
}

TEST(HostsFile, RefusesBadFilesNamingWhatIsWrong) {
  const std::string ground = R"({"name": "ground", "address": "10.77.0.1", "channel": true})";
  auto with = [&](const std::string& host) { return R"({"hosts": [)" + ground + ", " + host + "]}"; };
  EXPECT_NE(error_of("{hosts: ").find("not a JSON object"), std::string::npos);
  EXPECT_NE(error_of(R"({"hosts": []})").find("non-empty list of hosts"), std::string::npos);
  EXPECT_NE(error_of(R"({"hosts": [)" + ground + R"(], "server": "x"})").find("unknown key 'server'"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"name": "b", "address": "10.77.0.2", "user": "x"})"))
                .find("hosts[1]: unknown key 'user'"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"address": "10.77.0.2"})")).find("hosts[1]: has no name"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"name": "b"})")).find("hosts[1] (b): has no address"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"name": "b", "address": "10.77.0.300"})"))
                .find("hosts[1] (b).address: '10.77.0.300' is not an IPv4 address"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"name": "b", "address": "board1.local"})")).find("not an IPv4"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"name": "b", "address": "127.0.0.1"})")).find("is loopback"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"name": "b", "address": "239.255.0.1"})")).find("multicast"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"name": "b", "address": "10.77.0.2", "prefix": "ssh b"})"))
                .find("hosts[1] (b).prefix: must be a list of strings"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"name": "b", "address": "10.77.0.2", "prefix": ["ssh", ""]})"))
                .find("non-empty strings"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"name": "ground", "address": "10.77.0.2"})"))
                .find("hosts[1]: name 'ground' is also hosts[0]'s"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"name": "b", "address": "10.77.0.1"})"))
                .find("address 10.77.0.1 is also host ground's"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"name": "b", "address": "10.77.0.2", "agents": [4]})"))
                .find("hosts[1] (b).agents: must list agent indices 0 to 3 (the scenario has 4"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"name": "b", "address": "10.77.0.2", "agents": [1.5]})"))
                .find("agent indices"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"name": "b", "address": "10.77.0.2", "agents": 1})"))
                .find("must be a list of agent indices"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"name": "b", "address": "10.77.0.2", "channel": "yes"})"))
                .find("(b).channel: must be true or false"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"({"name": "b", "address": "10.77.0.2", "channel": true})"))
                .find("more than one host has \"channel\": true"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"hosts": [{"name": "b", "address": "10.77.0.2"}]})")
                .find("no host has \"channel\": true"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"hosts": [{"name": "g", "address": "10.77.0.1", "channel": true,
                 "agents": [1]}, {"name": "b", "address": "10.77.0.2", "agents": [1]}]})")
                .find("hosts[1] (b).agents: agent 1 is also on host g"),
            std::string::npos);
  const std::vector<NodeKind> mixed{NodeKind::kProcess, NodeKind::kVirtual};
  EXPECT_NE(error_of(with(R"({"name": "b", "address": "10.77.0.2", "agents": [1]})"), mixed)
                .find("agent 1 is a virtual node, not a process node (see --nodes)"),
            std::string::npos);
}

TEST(HostsFile, TheScenarioMayNameAnAgentsHostIfTheFileAgrees) {
  const std::string file = R"({"hosts": [
      {"name": "ground", "address": "10.77.0.1", "channel": true},
      {"name": "b1", "address": "10.77.0.2", "agents": [0]},
      {"name": "b2", "address": "10.77.0.3"}]})";
  auto r = parse_hosts_file("h.json", file, kFourProcesses, {"b1", "", "b2", "ground"});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->host_of, (std::vector<int>{1, 0, 2, 0}));
  auto unknown = parse_hosts_file("h.json", file, kFourProcesses, {"", "b9"});
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().message,
            "--hosts: h.json: hosts: the scenario's agents[1].host 'b9' is not a host of this file");
  auto contradicts = parse_hosts_file("h.json", file, kFourProcesses, {"b2"});
  ASSERT_FALSE(contradicts.ok());
  EXPECT_NE(contradicts.error().message.find(
                "agents[0].host 'b2', but the file puts agent 0 on host b1"),
            std::string::npos)
      << contradicts.error().message;
  auto virtual_node = parse_hosts_file("h.json", file, {NodeKind::kProcess, NodeKind::kVirtual},
                                       {"", "b2"});
  ASSERT_FALSE(virtual_node.ok());
  EXPECT_NE(virtual_node.error().message.find("agent 1 is a virtual node"), std::string::npos);
}

TEST(HostsFile, AFileThatCannotBeReadIsNotFound) {
  auto r = load_hosts_file("/nonexistent/hosts.json", kFourProcesses);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Code::kNotFound);
  EXPECT_NE(r.error().message.find("/nonexistent/hosts.json"), std::string::npos);
}

}  // namespace
}  // namespace tacc::launch
