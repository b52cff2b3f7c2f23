#include "channel_emulator/dds/channel_flags.hpp"

#include "agent/common/cli_flags.hpp"
#include "agent/common/version.hpp"
#include "agent/dds/discovery.hpp"
#include "agent/dds/security.hpp"
#include "agent/gate/gate_flags.hpp"
#include "channel_emulator/engine/run_flags.hpp"

namespace tacc::channel {

const ToolFlags& channel_tool_flags() {
  static const ToolFlags tool = [] {
    ToolFlags t;
    t.program = "tacc_channel";
    t.about =
        "The TDMA channel emulator of one swarm: hosts the virtual nodes, relays the process and "
        "remote\nnodes' bids over DDS, and writes the run directory (summary.json, frames.csv, "
        "record.pb).";
    t.flags = {flag_required("scenario", "FILE", "the scenario file (JSON)"),
               flag_required("out", "DIR", "the run directory"),
               flag_value("seed", "N", "the run's seed (default: the scenario file's)"),
               flag_value("nodes", "process|virtual|mixed:K|scenario",
                          "which nodes are DDS nodes: every one, none, agents 0..K-1, or each "
                          "agent's `node` field",
                          "scenario"),
               flag_value("clock", "virtual|realtime",
                          "a barrier per frame, or frames paced by the wall clock", "virtual")};
    for (FlagSpec& f : forwarded_run_flags()) t.flags.push_back(std::move(f));
    t.flags.push_back(
        flag_value("domain", "D", "DDS domain, 0 to 232 (default $TACC_DDS_DOMAIN, else 0)", "0"));
    t.flags.push_back(flag_value("profile", "XML",
                                 "DDS participant profile file (default: the loopback-only "
                                 "profile shipped in share/tacc/dds)"));
    t.flags.push_back(flag_value("interface", "ADDR",
                                 "multi-host runs: this host's address on the swarm network, "
                                 "the only one DDS uses; the run's discovery server listens on "
                                 "ADDR:7100+D (default: 127.0.0.1)"));
    t.flags.push_back(flag_value("run-id", "R",
                                 "accept only this run's samples; 0: any (default $TACC_RUN_ID, "
                                 "else 0)",
                                 "0"));
    t.flags.push_back(flag_value("security", "DIR",
                                 "DDS Security: the run's security directory (its channel "
                                 "identity; default $TACC_DDS_SECURITY, else none)"));
    t.flags.push_back(agent::gate_flag("always"));
    t.flags.push_back(flag_switch("greedy",
                                  "a policy gate of the virtual nodes takes its more likely "
                                  "action instead of a draw (as tacc_eval --greedy)"));
    t.flags.push_back(flag_value("serve", "PORT",
                                 "serve the live view on http://127.0.0.1:PORT/ (0: a free "
                                 "port, printed); after the run it serves every frame until "
                                 "interrupted"));
    t.flags.push_back(flag_switch("quiet", "no progress line"));
    t.footer =
        "Exit codes: 0 done, 2 bad flags or scenario, 1 a runtime failure or a run that could "
        "not do\nits job (summary.json's `failed`), 130 interrupted.";
    return t;
  }();
  return tool;
}

Error channel_usage_error(const std::string& what) {
  return usage_error(channel_tool_flags(), what);
}

Result<ChannelRunOptions> parse_channel_flags(int argc, char** argv) {
  auto flags = Flags::parse(argc, argv, channel_tool_flags());
  if (!flags) return channel_usage_error(flags.error().message);
  ChannelRunOptions o;
  if (flags->help_requested() || flags->version_requested()) {
    o.help = flags->help_requested();
    o.version = flags->version_requested();
    return o;
  }
  o.command_line = command_line(argc, argv);
  if (!flags->has("scenario") || !flags->has("out"))
    return channel_usage_error("--scenario and --out are required");
  auto seed = flags->get_uint64("seed", 0);
  auto domain = flags->get_int("domain", o.domain, 0, 232);
  auto run_id = flags->get_uint64("run-id", o.run_id);
  auto serve = flags->get_int("serve", 0, 0, 65535);
  if (auto e = first_error(seed, domain, run_id, serve)) return channel_usage_error(*e);
  auto forwarded = parse_forwarded_run_flags(*flags);
  if (!forwarded) return channel_usage_error(forwarded.error().message);
  auto gate = agent::parse_gate_flag(flags->get_or("gate", "always"));
  if (!gate) return channel_usage_error(gate.error().message);
  const std::string clock = flags->get_or("clock", "virtual");
  if (clock == "realtime")
    o.clock = ClockMode::kRealtime;
  else if (clock != "virtual")
    return channel_usage_error("--clock: must be virtual or realtime, got '" + clock + "'");
  o.scenario_path = *flags->get("scenario");
  o.out = *flags->get("out");
  if (flags->has("seed")) o.seed = *seed;
  o.nodes = flags->get_or("nodes", o.nodes);
  o.realtime_scale = forwarded->scale.value_or(o.realtime_scale);
  o.frames = forwarded->frames.value_or(o.frames);
  o.domain = static_cast<int>(*domain);
  o.profile = flags->get_or("profile", "");
  o.interface_address = flags->get_or("interface", "");
  if (!o.interface_address.empty())
    if (auto st = agent::check_host_address("--interface", o.interface_address); !st)
      return channel_usage_error(st.error().message);
  o.barrier_timeout_ms = forwarded->barrier_timeout_ms.value_or(o.barrier_timeout_ms);
  o.discovery_timeout_s = forwarded->discovery_timeout_s.value_or(o.discovery_timeout_s);
  o.lookahead = forwarded->lookahead.value_or(o.lookahead);
  o.run_id = *run_id;
  if (auto st = agent::run_from_environment(flags->has("domain"), &o.domain, flags->has("run-id"),
                                            &o.run_id);
      !st)
    return channel_usage_error(st.message());
  o.security_dir = agent::security_dir_from(flags->get_or("security", ""));
  if (flags->has("greedy") && gate->options.kind != agent::GateKind::kPolicy)
    return channel_usage_error("--greedy: needs --gate policy:FILE");
  o.gate = std::move(gate->options);
  o.gate.greedy = flags->has("greedy");
  o.gate_spec = gate->spec;
  o.quiet = flags->has("quiet");
  if (flags->has("serve")) o.serve = static_cast<int>(*serve);
  return o;
}

}  // namespace tacc::channel
