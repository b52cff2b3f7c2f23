#include "channel_emulator/engine/run_flags.hpp"

namespace tacc::channel {

std::vector<FlagSpec> forwarded_run_flags() {
  return {
      flag_value("frames", "N", "frames to run, 0 to 10000000; 0: the scenario's episode_frames",
                 "0"),
      flag_value("scale", "X",
                 "realtime clock: emulated seconds per wall second, 0.001 to 1000000 (a frame "
                 "is 22.08 ms / X)",
                 "1"),
      flag_value("barrier-timeout-ms", "MS",
                 "virtual clock: how long a frame waits for a node's Uplink before it marks the "
                 "node down, 1 to 3600000",
                 "2000"),
      flag_value("discovery-timeout-s", "S",
                 "how long the channel waits for the DDS nodes' hello (and their ready for an "
                 "episode) after the last one that came, 0.1 to 3600",
                 "20"),
      flag_value("lookahead", "on|off",
                 "skip the barrier round trip to a DDS node in the frames its last uplink says "
                 "it cannot act in (same frames.csv); off: every node every frame",
                 "on")};
}

Result<ForwardedRunFlags> parse_forwarded_run_flags(const Flags& flags) {
  auto frames = flags.get_int("frames", 0, 0, 10'000'000);
  auto scale = flags.get_double("scale", 1.0, 1e-3, 1e6);
  auto barrier = flags.get_int("barrier-timeout-ms", 2000, 1, 3'600'000);
  auto discovery = flags.get_double("discovery-timeout-s", 20.0, 0.1, 3600);
  if (auto e = first_error(frames, scale, barrier, discovery)) return Error::invalid_argument(*e);
  ForwardedRunFlags out;
  if (flags.has("lookahead")) {
    const std::string v = flags.get_or("lookahead", "on");
    if (v != "on" && v != "off")
      return Error::invalid_argument("--lookahead: must be on or off, got '" + v + "'");
    out.lookahead = v == "on";
  }
  if (flags.has("frames")) out.frames = static_cast<int>(*frames);
  if (flags.has("scale")) out.scale = *scale;
  if (flags.has("barrier-timeout-ms")) out.barrier_timeout_ms = static_cast<int>(*barrier);
  if (flags.has("discovery-timeout-s")) out.discovery_timeout_s = *discovery;
  return out;
}

}  // namespace tacc::channel
