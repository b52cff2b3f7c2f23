// The flags of an emulation run that tacc_launch passes on to tacc_channel as given: declared and
// checked once, here, so both tools show them alike and tacc_launch refuses a bad one before it
// starts any process.
#pragma once

#include <optional>
#include <vector>

#include "agent/common/cli_flags.hpp"
#include "agent/common/status.hpp"

namespace tacc::channel {

// --frames, --scale, --barrier-timeout-ms, --discovery-timeout-s, --lookahead, with their ranges
// in the help.
std::vector<FlagSpec> forwarded_run_flags();

// What of them was given (unset: the channel's default, ChannelRunOptions).
struct ForwardedRunFlags {
  std::optional<int> frames;                  // [0, 10'000'000]; 0: the scenario's episode_frames
  std::optional<double> scale;                // [1e-3, 1e6] emulated seconds per wall second
  std::optional<int> barrier_timeout_ms;      // [1, 3'600'000]
  std::optional<double> discovery_timeout_s;  // [0.1, 3600]
  std::optional<bool> lookahead;              // on | off
};

// Errors: kInvalidArgument naming the flag and its range ("--scale: must be in [...], got 0").
Result<ForwardedRunFlags> parse_forwarded_run_flags(const Flags& flags);

}  // namespace tacc::channel
