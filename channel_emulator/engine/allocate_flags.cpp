#include "channel_emulator/engine/allocate_flags.hpp"

#include <string>

#include "agent/common/cli_flags.hpp"
#include "agent/common/version.hpp"

namespace tacc::channel {

const char* const kAllocateUsage =
    "usage: tacc_allocate --scenario FILE --out DIR [--algorithm sga|cbba|acbba] [--seed N]\n"
    "         [--medium ideal|lossy] [--loss P] [--max-delay STEPS] [--medium-seed N]\n"
    "         [--acbba-rules total-order|paper] [--refresh STEPS] [--max-steps N] "
    "[--no-early-stop]\n";

namespace {

Error usage_error(const std::string& what) {
  const std::string usage = kAllocateUsage;
  // Without its last newline: the program ends the message's line.
  return Error::invalid_argument(what + "\n" + usage.substr(0, usage.size() - 1));
}

}  // namespace

Result<AllocationRunOptions> parse_allocate_flags(int argc, char** argv) {
  auto flags = Flags::parse(argc, argv,
                            {"scenario", "out", "algorithm", "seed", "medium", "loss", "max-delay",
                             "medium-seed", "acbba-rules", "refresh", "max-steps"},
                            {"no-early-stop", "help"});
  if (!flags) return usage_error(flags.error().message);
  AllocationRunOptions o;
  if (flags->has("help") || flags->version_requested()) {
    o.help = flags->has("help");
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
