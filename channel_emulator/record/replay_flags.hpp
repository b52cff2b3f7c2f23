// tacc_replay's command line into ReplayOptions; the replay itself is replay_record()
// (run_output.hpp).
#pragma once

#include <filesystem>
#include <optional>

#include "agent/common/cli_flags.hpp"
#include "agent/common/status.hpp"

namespace tacc::channel {

struct ReplayOptions {
  std::filesystem::path record;  // a run's record.pb
  std::filesystem::path out;     // where frames.csv and summary.json are recomputed
  std::optional<int> serve;      // --serve PORT: the live view's port (0: any free one)
  bool version = false;          // --version: nothing to run
  bool help = false;             // -h/--help: nothing to run
};

// The flags tacc_replay accepts (its usage line and --help are made from them).
const ToolFlags& replay_tool_flags();

// Parses argv (argv[0] is the program). Every error is kInvalidArgument, the message naming the
// flag, with the usage after it. -h/--help sets `help`, --version `version`, and neither checks
// anything else.
Result<ReplayOptions> parse_replay_flags(int argc, char** argv);

}  // namespace tacc::channel
