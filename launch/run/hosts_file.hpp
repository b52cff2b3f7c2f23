// tacc_launch --hosts FILE (and tacc_trainer --mode dds --hosts FILE, swarm s placed by
// for_swarm(s)): the hosts of a multi-host run and which agents run where. A JSON file:
//   {"hosts": [
//     {"name": "ground", "address": "10.77.0.1", "channel": true},
//     {"name": "board1", "address": "10.77.0.2", "prefix": ["ssh", "board1"], "agents": [0, 1]},
//     {"name": "board2", "address": "10.77.0.3", "prefix": ["ssh", "board2"], "agents": [2, 3],
//      "bin_dir": "/opt/tacc/bin"}]}
// `address`: the host's IPv4 address on the swarm network (every DDS socket of its processes is
// bound there only; the channel host's is the run's discovery server, ADDR:7100+D). `prefix`: the
// command that runs a program there, the program's argv appended ([] or absent: this machine).
// `agents`: the process nodes it runs; process nodes no host lists run on the channel's host.
// `bin_dir`: where tacc_channel / tacc_agent are on that host (default: next to tacc_launch).
// `swarms` (tacc_trainer --swarms K only): the swarms (0 to K-1) whose `agents` the host runs;
// absent: every swarm. An agent may be on two hosts only for swarms apart.
// Exactly one host has "channel": true.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "agent/common/status.hpp"
#include "agent/scenario/scenario.hpp"

namespace tacc::launch {

struct Host {
  std::string name;
  std::string address;              // IPv4, checked
  std::vector<std::string> prefix;  // empty: runs here
  std::vector<int> agents;          // as listed (ascending after parse_hosts_file)
  std::string bin_dir;              // empty: the launcher's
  bool channel = false;
  std::vector<int> swarms;          // ascending; empty: every swarm
};

struct HostsFile {
  std::vector<Host> hosts;  // in the file's order
  int channel_host = 0;     // index into hosts
  // host_of[a]: the index of agent a's host, for every agent of the scenario (the channel's host
  // for those no host lists; virtual nodes stay inside the channel, wherever it runs). Hosts
  // with `swarms` are not in it: for_swarm() puts them in.
  std::vector<int> host_of;
};

// The placement of swarm `swarm`: host_of with the agents of the hosts whose `swarms` list it.
HostsFile for_swarm(const HostsFile& hosts, int swarm);
// The first host with `swarms`, as "hosts[i] (NAME).swarms", and its index; {-1, ""} if none.
std::pair<int, std::string> first_swarms_key(const HostsFile& hosts);

// Parses `text` (the file at `path`, named in the errors) against the run's node kinds and the
// hosts the scenario names for its agents (`scenario_hosts[a]`, agent a's `host` field; empty
// strings or a short vector: none).
// kInvalidArgument for anything wrong, the message "--hosts: PATH: what and where" (not JSON, an
// unknown key, a missing or mistyped field, an address that is not an IPv4 host address or is on
// loopback, two hosts with one name or address, no or two channel hosts, an agent out of range,
// on two hosts, or not a process node; a scenario host the file does not have, or that the file
// contradicts).
Result<HostsFile> parse_hosts_file(const std::string& path, const std::string& text,
                                   const std::vector<agent::NodeKind>& kinds,
                                   const std::vector<std::string>& scenario_hosts = {});
// Reads and parses the file (kNotFound if it cannot be read).
Result<HostsFile> load_hosts_file(const std::string& path,
                                  const std::vector<agent::NodeKind>& kinds,
                                  const std::vector<std::string>& scenario_hosts = {});

// What tacc_launch and tacc_trainer --mode dds --hosts both do with a hosts file.
// Looks each host's prefix program up in PATH (the children are exec'd by path); kInvalidArgument
// "--hosts: PATH: host NAME's prefix: ..." for one that is not found.
Status resolve_prefixes(const std::string& path, HostsFile& hosts);
// env(1) with the run's variables (agent/dds/security.hpp: run_from_environment): a command
// prefix (ssh) may not pass the environment on, so they go on the command line after it.
// `security_dir` empty: none.
std::vector<std::string> env_after_prefix(int domain, uint64_t run_id,
                                          const std::string& security_dir);
// Where the tools are on `host`: its bin_dir, or `local_bin` if it gives none.
std::filesystem::path host_bin_dir(const Host& host, const std::filesystem::path& local_bin);
// The command line that runs tacc_agent `args` as node `node` on hosts.host_of[node]: that host's
// prefix, `env` after a non-empty prefix, the program in host_bin_dir, then --node N, `args`
// and the flags that put it on the swarm network (--interface its address, --server the channel
// host's).
std::vector<std::string> remote_agent_command(const HostsFile& hosts, int node,
                                              const std::vector<std::string>& env,
                                              const std::filesystem::path& local_bin,
                                              const std::vector<std::string>& args);

// Writes `file` (logs/hosts.txt): which process ran where, a line "channel NAME ADDRESS" and
// one "agent N NAME ADDRESS" per process node of `kinds`.
Status write_placement(const std::filesystem::path& file, const HostsFile& hosts,
                       const std::vector<agent::NodeKind>& kinds);

}  // namespace tacc::launch
