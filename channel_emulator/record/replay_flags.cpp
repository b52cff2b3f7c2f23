#include "channel_emulator/record/replay_flags.hpp"

#include <string>

#include "agent/common/cli_flags.hpp"

namespace tacc::channel {

const char* const kReplayUsage = "usage: tacc_replay --record DIR/record.pb --out OUT_DIR\n";

Result<ReplayOptions> parse_replay_flags(int argc, char** argv) {
  auto flags = Flags::parse(argc, argv, {"record", "out"});
  std::string what;
  if (!flags)
    what = flags.error().message;
  else if (flags->version_requested())
    return ReplayOptions{{}, {}, true};
  else if (!flags->has("record") || !flags->has("out"))
    what = "--record and --out are required";
  if (!what.empty()) {
    const std::string usage = kReplayUsage;
    // Without its last newline: the program ends the message's line.
    return Error::invalid_argument(what + "\n" + usage.substr(0, usage.size() - 1));
  }
  return ReplayOptions{*flags->get("record"), *flags->get("out")};
}

}  // namespace tacc::channel
