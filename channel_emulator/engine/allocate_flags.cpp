#include "channel_emulator/engine/allocate_flags.hpp"

#include <string>

#include "agent/common/cli_flags.hpp"
#include "agent/common/version.hpp"

namespace tacc::channel {

const ToolFlags& allocate_tool_flags() {
  static const ToolFlags tool{
      "tacc_allocate",
      "n allocation agents in one process over an ideal or lossy medium, or the central SGA\n"
      "reference; writes DIR/scenario.json (resolved) and DIR/summary.json.",
      {flag_required("scenario", "FILE", "the scenario file (JSON)"),
       flag_required("out", "DIR", "the run directory"),
       flag_value("algorithm", "sga|cbba|acbba", "the allocation", "acbba"),
       flag_value("seed", "N", "the run's seed (default: the scenario file's)"),
       flag_value("medium", "ideal|lossy",
                  "every message delivered the next step, or lost and "
                  "delayed",
                  "ideal"),
       flag_value("loss", "P", "lossy: the loss probability per (message, receiver), 0 to 1",
                  "0.2"),
       flag_value("max-delay", "STEPS", "lossy: the largest delay, 1 to 1000 steps", "3"),
       flag_value("medium-seed", "N", "lossy: the medium's seed (default: the run's seed)"),
       flag_value("acbba-rules", "total-order|paper", "ACBBA's consensus table", "total-order"),
       flag_value("refresh", "STEPS",
                  "ACBBA: resend everything after this many silent steps, 0 to 1000000; 0: never",
                  "0"),
       flag_value("max-steps", "N",
                  "the step limit, 0 to 10000000; 0: the scenario's episode_frames", "0"),
       flag_switch("no-early-stop", "run to the step limit even when the allocation has settled")},
      "Exit codes: 0 done, 2 bad flags or scenario, 1 anything else (I/O)."};
  return tool;
}

namespace {

Error usage_error(const std::string& what) {
  return tacc::usage_error(allocate_tool_flags(), what);
}

}  // namespace

Result<AllocationRunOptions> parse_allocate_flags(int argc, char** argv) {
  auto flags = Flags::parse(argc, argv, allocate_tool_flags());
  if (!flags) return usage_error(flags.error().message);
  AllocationRunOptions o;
  if (flags->help_requested() || flags->version_requested()) {
    o.help = flags->help_requested();
    o.version = flags->version_requested();
    return o;
  }
  o.command_line = command_line(argc, argv);
  if (!flags->has("scenario")) return usage_error("--scenario is required");
  if (!flags->has("out")) return usage_error("--out is required");
  auto algorithm = parse_allocation_algorithm(flags->get_or("algorithm", "acbba"));
  if (!algorithm) return usage_error("--algorithm: " + algorithm.error().message);
  o.run.algorithm = *algorithm;
  const std::string rules = flags->get_or("acbba-rules", "total-order");
  if (rules == "paper")
    o.run.acbba_rules = agent::AcbbaRules::kPaper;
  else if (rules != "total-order")
    return usage_error("--acbba-rules: must be total-order or paper, got '" + rules + "'");
  auto refresh = flags->get_int("refresh", 0, 0, 1'000'000);
  auto max_steps = flags->get_int("max-steps", 0, 0, 10'000'000);
  auto loss = flags->get_double("loss", o.loss, 0.0, 1.0);
  auto max_delay = flags->get_int("max-delay", o.max_delay_steps, 1, 1000);
  auto seed = flags->get_uint64("seed", 0);
  auto medium_seed = flags->get_uint64("medium-seed", 0);
  if (auto e = first_error(refresh, max_steps, loss, max_delay, seed, medium_seed))
    return usage_error(*e);
  const std::string medium = flags->get_or("medium", "ideal");
  if (medium == "lossy")
    o.medium = MediumKind::kLossy;
  else if (medium != "ideal")
    return usage_error("--medium: must be ideal or lossy, got '" + medium + "'");
  o.scenario_path = *flags->get("scenario");
  o.out = *flags->get("out");
  o.run.acbba_refresh_period_steps = static_cast<int>(*refresh);
  o.run.max_steps = static_cast<int>(*max_steps);
  o.run.stop_when_settled = !flags->has("no-early-stop");
  o.loss = *loss;
  o.max_delay_steps = static_cast<int>(*max_delay);
  if (flags->has("seed")) o.seed = *seed;
  if (flags->has("medium-seed")) o.medium_seed = *medium_seed;
  return o;
}

}  // namespace tacc::channel
