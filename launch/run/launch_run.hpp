// One emulation run as tacc_launch starts it: the channel (tacc_channel) plus one tacc_agent
// process per process node, on a DDS domain of its own (held by a lock file for the run's
// lifetime, so two runs side by side never cross-talk), supervised until every process is gone.
//  - the channel ends the run: the agents get its stop command, then 3 s to leave, then SIGTERM
//    and SIGKILL 3 s after that;
//  - an agent that dies is reported and the run goes on without it (the channel marks it down);
//  - an interruption (Ctrl-C, SIGTERM) sends SIGTERM to everything, and SIGKILL after 5 s.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "agent/common/cli_flags.hpp"
#include "agent/common/status.hpp"
#include "agent/scenario/scenario.hpp"
#include "launch/process/processes.hpp"
#include "launch/run/hosts_file.hpp"

namespace tacc::launch {

struct LaunchOptions {
  std::string scenario;           // the scenario file (required)
  std::filesystem::path out;      // the run directory (required), with logs/ for the agents
  std::string clock = "virtual";  // virtual | realtime
  std::string nodes = "process";  // process | virtual | mixed:K | scenario
  std::optional<uint64_t> seed;   // empty: the scenario file's
  int domain = -1;                // -1: the first free one of 1-232
  // DDS participant profile XML; empty: the loopback default.
  std::optional<std::string> profile;
  // The hosts file (launch/run/hosts_file.hpp); empty: everything on this machine, on loopback.
  std::optional<std::string> hosts;
  // always | acbba | event | random:P | policy:FILE | policy:topic (agent/gate/gate_flags.hpp;
  // `full` is acbba's deprecated alias); empty: the agents' default.
  std::optional<std::string> gate;
  // tacc_channel's own flags, passed on as given ("frames", "200"): frames, scale,
  // barrier-timeout-ms, discovery-timeout-s, lookahead.
  std::vector<std::pair<std::string, std::string>> channel_flags;
  // DDS Security (--security on|off); empty: on when a node is remote. A local run's security
  // directory is a temporary one, removed at the end; with remote nodes it is DIR/security, kept
  // for the remote hosts' agents.
  std::optional<bool> security;
  bool quiet = false;  // no progress line (and tacc_channel --quiet)
  // Where tacc_channel and tacc_agent are; empty: next to the running program.
  std::filesystem::path bin_dir;
  // Progress and problems, one line each as they happen; empty: log::info("launch", ...).
  std::function<void(const std::string&)> report;
  // The launcher's own command line: the channel and the agents are told it (TACC_LAUNCHED_BY,
  // agent/common/version.hpp), and the run's provenance records it. Empty: not recorded.
  std::string command_line;
};

// tacc_launch's flags (launch_tool_flags(), launch/run/launch_flags.hpp) as options. Errors are
// the flags' (a number that does not parse or is out of the channel's range: --frames -5,
// --scale 0); --scenario and --out are required. Reads no file. `report` is left empty.
Result<LaunchOptions> launch_options(const Flags& flags);

class LaunchRun {
 public:
  // Checks the options against the scenario, the --profile file (check_profile_file), the
  // --hosts file (parse_hosts_file; not with --profile) and the --gate (its policy file loaded),
  // then creates the run directory and takes the domain; starts
  // nothing.
  // Errors about a flag name it first ("--nodes: ..."); invalid argument, not found or
  // corruption for bad input; I/O or unavailable (no free domain) for the rest.
  static Result<std::unique_ptr<LaunchRun>> create(const LaunchOptions& options);

  // Starts the processes and supervises them until every one is gone (`interrupted` becoming
  // non-zero is the interruption). Every problem has been reported (options.report) by the time
  // it returns: interrupted; invalid argument (the channel exited with code 2); unavailable (the
  // channel failed otherwise, or could not be started, or the run could not do its job:
  // summary.json's `failed`, whose reasons are the error's message). Call once.
  Status run(const std::atomic<int>* interrupted);

  std::filesystem::path summary_path() const { return out_ / "summary.json"; }
  // The tacc_channel command line run() starts (argv[0] the program).
  const std::vector<std::string>& channel_command() const { return channel_args_; }

 private:
  LaunchRun() = default;
  void report(const std::string& line) const;
  // Where the tools are on `host` (null: this machine), and agent a's command line (its host's
  // prefix first).
  std::filesystem::path bin_dir(const Host* host) const;
  std::vector<std::string> agent_command(int a) const;

  LaunchOptions options_;
  agent::Scenario scenario_;
  std::vector<agent::NodeKind> kinds_;
  std::filesystem::path out_;
  DomainLock lock_;
  uint64_t run_id_ = 0;
  std::vector<std::string> channel_args_;
  std::vector<std::string> common_args_;  // what the channel and every agent are given
  bool remote_ = false;  // a node is remote
  bool security_ = false;
  std::filesystem::path security_dir_;  // the run's DDS Security directory; empty: none
  bool security_dir_temporary_ = false;
  std::filesystem::path bin_;
  // Makes the security directory (tacc_security) and tells the children where it is.
  Status make_security();
  std::optional<HostsFile> hosts_;  // --hosts
  std::vector<std::string> prefix_env_;  // env(1) and the run's variables, after a host's prefix
};

}  // namespace tacc::launch
