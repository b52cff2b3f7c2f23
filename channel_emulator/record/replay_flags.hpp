// tacc_replay's command line into ReplayOptions; the replay itself is replay_record()
// (run_output.hpp).
#pragma once

#include <filesystem>

#include "agent/common/status.hpp"

namespace tacc::channel {

struct ReplayOptions {
  std::filesystem::path record;  // a run's record.pb
  std::filesystem::path out;     // where frames.csv and summary.json are recomputed
  bool version = false;          // --version: nothing to run
};

// What follows the errors of the command line (tacc_replay has no --help).
extern const char* const kReplayUsage;

// Parses argv (argv[0] is the program). Every error is kInvalidArgument, the message naming the
// flag, with the usage after it. --version sets `version` and checks nothing else.
Result<ReplayOptions> parse_replay_flags(int argc, char** argv);

}  // namespace tacc::channel
