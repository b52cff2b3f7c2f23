// tacc_allocate's command line: the flags, their ranges and defaults, into AllocationRunOptions.
#pragma once

#include "agent/common/cli_flags.hpp"
#include "agent/common/status.hpp"
#include "channel_emulator/engine/allocation_run.hpp"

namespace tacc::channel {

// The flags tacc_allocate accepts (its usage line and --help are made from them).
const ToolFlags& allocate_tool_flags();

// Parses argv (argv[0] is the program). Every error is kInvalidArgument with the usage after the
// message, which names the flag. -h/--help sets `help`, --version `version`, and neither checks
// anything else. Reads no file: the scenario is AllocationRun's.
Result<AllocationRunOptions> parse_allocate_flags(int argc, char** argv);

}  // namespace tacc::channel
