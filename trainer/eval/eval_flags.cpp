#include "trainer/eval/eval_flags.hpp"

#include <tuple>

#include "agent/gate/gate_flags.hpp"

namespace tacc::trainer {

const ToolFlags& eval_tool_flags() {
  static const ToolFlags tool{
      "tacc_eval",
      "Evaluates a gate on a range of episode seeds (all nodes virtual) against always-transmit\n"
      "ACBBA on the same seeds; writes DIR/summary.json with the mean and 95% CI of each metric.",
      {flag_value("scenario", "FILE", "the scenario file (JSON); required unless --matrix"),
       [] {
         FlagSpec g = agent::gate_flag("");
         g.help += "; required unless --matrix";
         return g;
       }(),
       flag_value("seeds", "A-B",
                  "the episode seeds, A to B (at most 100001); required unless --matrix, where "
                  "it overrides the file's seeds"),
       flag_required("out", "DIR",
                     "where summary.json is written (--matrix: matrix.{json,csv,md} and "
                     "episodes.csv)"),
       flag_value("threads", "T", "episodes at once, 1 to 256", "2"),
       flag_switch("greedy", "a policy gate takes its more likely action instead of a draw"),
       flag_value("threshold", "T",
                  "a policy gate's P(transmit) threshold: with --greedy it transmits iff "
                  "P(transmit) > T (its output bias moved by log((1 - T) / T); a sampled gate's "
                  "probabilities move alike), T in (0, 1)",
                  "0.5"),
       flag_value("matrix", "FILE",
                  "run the hold-out matrix of FILE (scenario variants x gates x seeds against "
                  "the event gate and ACBBA, each variant's convergence floor) instead of one "
                  "gate; --scenario, --gate and --greedy do not apply")},
      "Exit codes: 0 done, 2 bad input, 1 I/O failure."};
  return tool;
}

Result<EvalCommand> parse_eval_flags(int argc, char** argv) {
  const ToolFlags& tool = eval_tool_flags();
  auto flags = Flags::parse(argc, argv, tool);
  if (!flags) return usage_error(tool, flags.error().message);
  EvalCommand c;
  if (flags->help_requested() || flags->version_requested()) {
    c.help = flags->help_requested();
    c.version = flags->version_requested();
    return c;
  }
  if (flags->has("matrix")) {
    if (!flags->has("out")) return usage_error(tool, "--out is required");
    for (const char* f : {"scenario", "gate", "greedy", "threshold"})
      if (flags->has(f))
        return usage_error(tool, std::string("--") + f +
                                     " does not apply with --matrix (the matrix file lists its "
                                     "scenarios and gates; policies are greedy unless it says "
                                     "\"sampled\")");
    c.matrix_path = *flags->get("matrix");
    if (flags->has("seeds")) {
      auto range = flags->get_seed_range("seeds", "");
      if (!range) return usage_error(tool, range.error().message);
      c.matrix_seeds = *range;
    }
    auto threads = flags->get_int("threads", 2, 1, 256);
    if (!threads) return usage_error(tool, threads.error().message);
    c.matrix_threads = static_cast<int>(*threads);
    c.out = *flags->get("out");
    return c;
  }
  for (const char* f : {"scenario", "gate", "seeds", "out"})
    if (!flags->has(f)) return usage_error(tool, std::string("--") + f + " is required");
  EvaluationOptions& o = c.evaluation;
  auto range = flags->get_seed_range("seeds", "");
  if (!range) return usage_error(tool, range.error().message);
  std::tie(o.first_seed, o.last_seed) = *range;
  auto threads = flags->get_int("threads", 2, 1, 256);
  if (!threads) return usage_error(tool, threads.error().message);
  o.threads = static_cast<int>(*threads);
  auto gate = agent::parse_gate_flag(*flags->get("gate"));
  if (!gate) {
    if (gate.error().code != Code::kInvalidArgument) return gate.error();
    return usage_error(tool, gate.error().message);
  }
  if (gate->options.kind == agent::GateKind::kPolicy && !gate->options.policy)
    return usage_error(tool,
                       "--gate: policy:topic is tacc_agent's (weights from a trainer); "
                       "tacc_eval needs policy:FILE");
  o.gate_name = gate->spec;
  o.gate = std::move(gate->options);
  o.gate.greedy = flags->has("greedy");
  if (flags->has("threshold")) {
    auto t = flags->get_double("threshold", 0.5, 1e-6, 1.0 - 1e-6);
    if (!t) return usage_error(tool, t.error().message);
    if (o.gate.kind != agent::GateKind::kPolicy)
      return usage_error(tool, "--threshold applies to a policy gate (--gate policy:FILE)");
    if (*t != 0.5) {
      o.gate.policy =
          std::make_shared<const agent::GatePolicy>(o.gate.policy->with_greedy_threshold(*t));
      o.gate_name += "@" + *flags->get("threshold");
    }
  }
  o.scenario_path = *flags->get("scenario");
  c.out = *flags->get("out");
  return c;
}

}  // namespace tacc::trainer
