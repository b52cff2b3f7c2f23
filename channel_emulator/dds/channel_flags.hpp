// tacc_channel's command line: the flags, their ranges and defaults, into ChannelRunOptions.
#pragma once

#include <string>

#include "agent/common/cli_flags.hpp"
#include "agent/common/status.hpp"
#include "channel_emulator/dds/channel_run.hpp"

namespace tacc::channel {

// The flags tacc_channel accepts (its usage line and --help are made from them).
const ToolFlags& channel_tool_flags();

// The error of a flag: kInvalidArgument, `what`, then the usage.
Error channel_usage_error(const std::string& what);

// Parses argv (argv[0] is the program). Every error is kInvalidArgument with the usage after the
// message, which names the flag. -h/--help sets `help`, --version `version`, and neither checks
// anything else. Reads no file but a --gate policy:FILE; the scenario (and --nodes, which depends
// on it) is ChannelRun's. `gate_spec` is --gate spelled canonically (agent/gate/gate_flags.hpp).
Result<ChannelRunOptions> parse_channel_flags(int argc, char** argv);

}  // namespace tacc::channel
