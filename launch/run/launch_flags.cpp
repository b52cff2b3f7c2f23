#include "launch/run/launch_flags.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>

#include "agent/gate/gate_flags.hpp"
#include "channel_emulator/engine/run_flags.hpp"

namespace tacc::launch {

const ToolFlags& launch_tool_flags() {
  static const ToolFlags tool = [] {
    ToolFlags t;
    t.program = "tacc_launch";
    t.about =
        "Starts one emulation run: tacc_channel and one tacc_agent per process node, supervises "
        "them and\ntears everything down on completion, on Ctrl-C / SIGTERM and when the channel "
        "dies. Every flag\nis checked before any process starts.";
    t.flags = {flag_required("scenario", "FILE", "the scenario file (JSON)"),
               flag_required("out", "DIR", "the run directory (agent logs in DIR/logs)"),
               flag_value("clock", "virtual|realtime",
                          "a barrier per frame, or frames paced by the wall clock", "virtual"),
               flag_value("nodes", "process|virtual|mixed:K|scenario",
                          "every agent a process, every one inside the channel, agents 0..K-1 "
                          "processes, or each agent's `node` field",
                          "process"),
               flag_value("seed", "N", "the run's seed (default: the scenario file's)")};
    for (FlagSpec& f : channel::forwarded_run_flags()) t.flags.push_back(std::move(f));
    t.flags.push_back(flag_value("profile", "XML",
                                 "DDS participant profile file for every process; it must name "
                                 "the profile 'tacc_participant' (default: the loopback-only "
                                 "profile shipped in share/tacc/dds)"));
    t.flags.push_back(flag_value("hosts", "FILE",
                                 "multi-host runs: the hosts (JSON: each one's address on the "
                                 "swarm network and the command that runs a program there) and "
                                 "the agents each runs; the channel host serves discovery"));
    t.flags.push_back(
        flag_value("domain", "D", "DDS domain, 1 to 232; -1: the first free one", "-1"));
    t.flags.push_back(flag_value(
        "security", "on|off",
        "DDS Security: a CA, certificates and signed permissions made for the run (tacc_security); "
        "default: on when the scenario has remote nodes (--nodes scenario) or with --hosts, else off"));
    t.flags.push_back(agent::gate_flag("always"));
    t.flags.push_back(flag_switch("quiet", "no progress line and no table"));
    t.footer =
        "Exit codes: 0 done, 2 bad flags or scenario, 1 failure (also a run that could not do "
        "its job),\n130 interrupted.";
    return t;
  }();
  return tool;
}

Status check_profile_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return Error::not_found("--profile: " + path + ": no such file");
  std::ifstream in(path);
  if (!in) return Error::not_found("--profile: " + path + ": cannot be read");
  // A profile file is small; reading the first MiB is enough to find the profile's name.
  std::string text(1 << 20, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<size_t>(in.gcount()));
  if (text.find(std::string("\"") + kParticipantProfileName + "\"") == std::string::npos)
    return Error::invalid_argument("--profile: " + path + ": names no participant profile '" +
                                   kParticipantProfileName +
                                   "' (see launch/dds/remote_example.xml)");
  return {};
}

}  // namespace tacc::launch
