#include "channel_emulator/record/replay_flags.hpp"

#include <string>

namespace tacc::channel {

const ToolFlags& replay_tool_flags() {
  static const ToolFlags tool{
      "tacc_replay",
      "Re-reads a run's record.pb and recomputes frames.csv and summary.json from it alone\n"
      "(identical to the run's, wall-clock fields aside).",
      {flag_required("record", "DIR/record.pb", "the run's record"),
       flag_required("out", "OUT_DIR", "where frames.csv and summary.json are recomputed")},
      "Exit codes: 0 done, 2 bad flags or a record that cannot be opened or is corrupt, 1 the\n"
      "output cannot be written."};
  return tool;
}

Result<ReplayOptions> parse_replay_flags(int argc, char** argv) {
  const ToolFlags& tool = replay_tool_flags();
  auto flags = Flags::parse(argc, argv, tool);
  if (!flags) return usage_error(tool, flags.error().message);
  ReplayOptions o;
  if (flags->help_requested() || flags->version_requested()) {
    o.help = flags->help_requested();
    o.version = flags->version_requested();
    return o;
  }
  if (!flags->has("record") || !flags->has("out"))
    return usage_error(tool, "--record and --out are required");
  o.record = *flags->get("record");
  o.out = *flags->get("out");
  return o;
}

}  // namespace tacc::channel
