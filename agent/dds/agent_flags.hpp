// tacc_agent's command line: the flags, their ranges and defaults, into AgentClientOptions.
#pragma once

#include "agent/common/cli_flags.hpp"
#include "agent/common/status.hpp"
#include "agent/dds/agent_client.hpp"

namespace tacc::agent {

// The flags tacc_agent accepts (its usage line and --help are made from them).
const ToolFlags& agent_tool_flags();

// Parses argv (argv[0] is the program). Every error is the message for the user, naming the flag:
// kInvalidArgument for the flags (with the usage when the command line is malformed or misses
// --node or --scenario), and --gate's errors as parse_gate() gives them (a policy file that is
// not there or is refused: kNotFound, kCorruption). -h/--help sets `help`, --version `version`,
// and neither checks anything else. The scenario file is read by AgentClient::run().
Result<AgentClientOptions> parse_agent_flags(int argc, char** argv);

}  // namespace tacc::agent
