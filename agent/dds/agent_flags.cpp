#include "agent/dds/agent_flags.hpp"

#include "agent/common/cli_flags.hpp"
#include "agent/dds/security.hpp"
#include "agent/gate/gate_flags.hpp"
#include "agent/scenario/scenario.hpp"

namespace tacc::agent {

const ToolFlags& agent_tool_flags() {
  static const ToolFlags tool{
      "tacc_agent",
      "One UAV as its own process: finds the channel over DDS, says hello and answers every "
      "Downlink\nwith one Uplink for the episode (tacc_launch starts one per process node).",
      {flag_required("node", "N", "this UAV's index in the scenario, 0 to agents-1"),
       flag_required("scenario", "FILE", "the scenario file (JSON), the channel's"),
       flag_value("domain", "D", "DDS domain, 0 to 232 (default $TACC_DDS_DOMAIN, else 0)", "0"),
       flag_value("profile", "XML",
                  "DDS participant profile file (default: the loopback-only profile shipped in "
                  "share/tacc/dds)"),
       flag_value("interface", "ADDR",
                  "multi-host runs: this host's address on the swarm network, the only one DDS "
                  "uses (default: 127.0.0.1)"),
       flag_value("server", "ADDR",
                  "multi-host runs: the channel host's address (its discovery server, port "
                  "7100+D); with --interface"),
       flag_value("run-id", "R", "follow only this run's samples; 0 follows any run", "0"),
       flag_value("security", "DIR",
                  "DDS Security: the run's security directory (its node_N identity; default "
                  "$TACC_DDS_SECURITY, else none)"),
       flag_value("timeout-s", "S",
                  "how long to wait for the channel, a silent channel or policy weights, "
                  "0.1 to 86400 s",
                  "30"),
       [] {
         FlagSpec g = gate_flag("always");
         g.value += "|policy:topic";
         g.help += "; policy:topic waits for the weights on the trainer's topic";
         return g;
       }(),
       flag_value("episodes", "N", "episodes to serve; 0: until the channel shuts the swarm down",
                  "1"),
       flag_switch("experience",
                   "publish every gate decision on the experience topic (policy "
                   "gates only)"),
       flag_switch("greedy",
                   "the policy's more likely action instead of a draw (policy gates "
                   "only)"),
       flag_switch("quiet", "no progress lines")},
      "Exit codes: 0 episodes done or stopped, 2 bad flags, scenario or episode mismatch, 1 DDS\n"
      "failure, a silent channel or missing weights, 130 interrupted."};
  return tool;
}

Result<AgentClientOptions> parse_agent_flags(int argc, char** argv) {
  const ToolFlags& tool = agent_tool_flags();
  auto flags = Flags::parse(argc, argv, tool);
  if (!flags) return usage_error(tool, flags.error().message);
  AgentClientOptions o;
  if (flags->help_requested() || flags->version_requested()) {
    o.help = flags->help_requested();
    o.version = flags->version_requested();
    return o;
  }
  if (!flags->has("node") || !flags->has("scenario"))
    return usage_error(tool, "--node and --scenario are required");
  auto node = flags->get_int("node", 0, 0, kMaxAgents - 1);
  auto domain = flags->get_int("domain", 0, 0, 232);
  auto run_id = flags->get_uint64("run-id", 0);
  auto timeout = flags->get_double("timeout-s", o.timeout_s, 0.1, 86400.0);
  auto episodes = flags->get_int("episodes", o.episodes, 0, 100'000'000);
  if (auto e = first_error(node, domain, run_id, timeout, episodes))
    return Error::invalid_argument(*e);
  auto gate = parse_gate_flag(flags->get_or("gate", "always"));
  if (!gate) return gate.error();
  o.node = static_cast<int>(*node);
  o.scenario_path = *flags->get("scenario");
  o.domain = static_cast<int>(*domain);
  o.profile = flags->get_or("profile", "");
  o.interface_address = flags->get_or("interface", "");
  o.server_address = flags->get_or("server", "");
  o.run_id = *run_id;
  if (auto st =
          run_from_environment(flags->has("domain"), &o.domain, flags->has("run-id"), &o.run_id);
      !st)
    return st.error();
  o.security_dir = security_dir_from(flags->get_or("security", ""));
  o.timeout_s = *timeout;
  o.gate = std::move(gate->options);
  o.episodes = static_cast<int>(*episodes);
  o.experience = flags->has("experience");
  o.greedy = flags->has("greedy");
  o.quiet = flags->has("quiet");
  if (auto st = validate(o); !st) return st.error();
  return o;
}

}  // namespace tacc::agent
