#include "channel_emulator/record/replay_flags.hpp"

#include <string>

namespace tacc::channel {

const ToolFlags& replay_tool_flags() {
  static const ToolFlags tool{
      "tacc_replay",
      "Re-reads a run's record.pb and recomputes frames.csv and summary.json from it alone\n"
      "(identical to the run's, wall-clock fields aside).",
      {flag_required("record", "DIR/record.pb", "the run's record"),
       flag_required("out", "OUT_DIR", "where frames.csv and summary.json are recomputed"),
       flag_value("serve", "PORT",
                  "then serve the replay's live view on http://127.0.0.1:PORT/ (0: a free port, "
                  "printed) until interrupted")},
      "Exit codes: 0 done (also when a --serve replay is interrupted), 2 bad flags, a --serve\n"
      "port that cannot be listened on, or a record that cannot be opened or is corrupt, 1 the\n"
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
  auto serve = flags->get_int("serve", 0, 0, 65535);
  if (!serve) return usage_error(tool, serve.error().message);
  if (flags->has("serve")) o.serve = static_cast<int>(*serve);
  o.record = *flags->get("record");
  o.out = *flags->get("out");
  return o;
}

}  // namespace tacc::channel
