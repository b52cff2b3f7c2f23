// What made an output: the tools' version (fixed at build time), the command line a tool was
// started with and the tools that started it. Every tool answers --version (agent/common/
// cli_flags.hpp) with version_line(), and writes provenance() into what it produces
// (idl/provenance.proto: summary.json, record.pb, policy files, training.csv).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "idl/provenance.pb.h"

namespace tacc {

// `git describe --tags --dirty` of the source tree when it was built ("v" dropped), or
// "<project version>-g<commit>[-dirty]" when no tag is reachable, or the project version alone when
// the tree was not a git checkout (an exported tarball) or git was missing. Build-time, per build
// (agent/common/write_build_version.cmake), not per CMake configure.
const std::string& tool_version();

// What --version prints: "<program> <tool_version()>" and a newline.
std::string version_line(std::string_view program);

// argv as one line a POSIX shell runs again: each argument single-quoted unless it consists only
// of characters that need no quoting (letters, digits, and @%+=:,./-_).
std::string command_line(int argc, const char* const* argv);
std::string command_line(const std::vector<std::string>& argv);

// The environment variable through which a tool tells the tools it starts who started them: the
// command lines, outermost first, one per line (tacc_sar -> tacc_launch -> tacc_channel).
inline constexpr const char* kLaunchedByVariable = "TACC_LAUNCHED_BY";

// The chain of command lines in TACC_LAUNCHED_BY (empty when the variable is unset).
std::vector<std::string> launched_by();
// Appends `command_line` to TACC_LAUNCHED_BY in this process's environment, so that every child
// started afterwards inherits it. Not thread-safe (setenv): call before starting threads.
void announce_launcher(const std::string& command_line);

// The tool's part of a provenance: tool (`program`), tool_version, command_line, launched_by.
idl::Provenance tool_provenance(std::string_view program, const std::string& command_line);

}  // namespace tacc
