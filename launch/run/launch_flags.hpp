// tacc_launch's command line: its flags (the channel's that it passes on declared once, in
// channel_emulator/engine/run_flags.hpp), into LaunchOptions (launch_options(), launch_run.hpp),
// and the checks of a DDS profile file that it makes before it starts any process.
#pragma once

#include <string>

#include "agent/common/cli_flags.hpp"
#include "agent/common/status.hpp"

namespace tacc::launch {

// The flags tacc_launch accepts (its usage line and --help are made from them).
const ToolFlags& launch_tool_flags();

// The participant profile every process of a run looks for in a --profile file
// (agent/dds/contract.hpp's kParticipantProfile; the launcher does not link DDS).
inline constexpr const char* kParticipantProfileName = "tacc_participant";

// A --profile file the processes can use: a regular, readable file that names the participant
// profile. Errors: kNotFound (missing, not a file, unreadable), kInvalidArgument (no such
// profile), the message starting "--profile: <path>".
Status check_profile_file(const std::string& path);

}  // namespace tacc::launch
