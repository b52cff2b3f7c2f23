#include "channel_emulator/dds/channel_flags.hpp"

#include "agent/common/cli_flags.hpp"
#include "agent/common/version.hpp"

namespace tacc::channel {

const char* const kChannelUsage =
    "usage: tacc_channel --scenario FILE --out DIR [--seed N] [--nodes "
    "process|virtual|mixed:K|scenario]\n"
    "         [--clock virtual|realtime] [--scale X] [--frames N] [--domain D] [--profile XML]\n"
    "         [--barrier-timeout-ms MS] [--discovery-timeout-s S] [--run-id R]\n"
    "         [--gate always|event|random:P|policy:FILE] [--quiet]\n";

Error channel_usage_error(const std::string& what) {
  const std::string usage = kChannelUsage;
  // Without its last newline: the program ends the message's line.
  return Error::invalid_argument(what + "\n" + usage.substr(0, usage.size() - 1));
}

Result<ChannelRunOptions> parse_channel_flags(int argc, char** argv) {
  auto flags =
      Flags::parse(argc, argv,
                   {"scenario", "out", "seed", "nodes", "clock", "scale", "frames", "domain",
                    "profile", "barrier-timeout-ms", "discovery-timeout-s", "run-id", "gate"},
                   {"quiet", "help"});
  if (!flags) return channel_usage_error(flags.error().message);
  ChannelRunOptions o;
  if (flags->has("help") || flags->version_requested()) {
    o.help = flags->has("help");
    o.version = flags->version_requested();
    return o;
  }
  o.command_line = command_line(argc, argv);
  if (!flags->has("scenario") || !flags->has("out"))
    return channel_usage_error("--scenario and --out are required");
  auto seed = flags->get_uint64("seed", 0);
  auto frames = flags->get_int("frames", o.frames, 0, 10'000'000);
  auto scale = flags->get_double("scale", o.realtime_scale, 1e-3, 1e6);
  auto domain = flags->get_int("domain", o.domain, 0, 232);
  auto barrier = flags->get_int("barrier-timeout-ms", o.barrier_timeout_ms, 1, 3'600'000);
  auto discovery = flags->get_double("discovery-timeout-s", o.discovery_timeout_s, 0.1, 3600);
  auto run_id = flags->get_uint64("run-id", o.run_id);
  if (auto e = first_error(seed, frames, scale, domain, barrier, discovery, run_id))
    return channel_usage_error(*e);
  auto gate = agent::parse_gate(flags->get_or("gate", "always"));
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
  o.realtime_scale = *scale;
  o.frames = static_cast<int>(*frames);
  o.domain = static_cast<int>(*domain);
  o.profile = flags->get_or("profile", "");
  o.barrier_timeout_ms = static_cast<int>(*barrier);
  o.discovery_timeout_s = *discovery;
  o.run_id = *run_id;
  o.gate = std::move(*gate);
  o.gate_spec = flags->get_or("gate", "always");
  o.quiet = flags->has("quiet");
  return o;
}

}  // namespace tacc::channel
