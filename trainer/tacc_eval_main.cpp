// tacc_eval: evaluates a gate on a range of episode seeds (all nodes virtual) against ACBBA with
// always-transmit on the same seeds, and writes DIR/summary.json with the mean and 95% CI of
// conflict ratio, overhead (bytes per frame), convergence time (frames and ms) and total reward,
// each with its change versus ACBBA in percent (trainer/eval/evaluation.hpp).
//   tacc_eval --scenario FILE --gate acbba|always|event|random:P|policy:FILE --seeds A-B --out DIR
// ("acbba" is always-transmit, the gate `full`.) Exit codes: 0 done, 2 bad input, 1 I/O failure.
//   tacc_eval --matrix FILE --out DIR [--seeds A-B] [--threads T]
// runs the hold-out matrix of FILE (trainer/eval/matrix.hpp; --seeds overrides the file's) and
// writes DIR/matrix.{json,csv,md} and DIR/episodes.csv.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <tuple>

#include "agent/common/cli_flags.hpp"
#include "agent/common/version.hpp"
#include "agent/node/agent_node.hpp"
#include "trainer/eval/evaluation.hpp"
#include "trainer/eval/matrix.hpp"

namespace {

using namespace tacc;

int usage_error(const std::string& what) {
  std::cerr << "tacc_eval: " << what
            << "\nusage: tacc_eval --scenario FILE --gate acbba|always|event|random:P|policy:FILE "
               "--seeds A-B --out DIR\n"
               "         [--threads T] [--greedy]\n"
               "       tacc_eval --matrix FILE --out DIR [--seeds A-B] [--threads T]\n";
  return 2;
}

int fail(const Error& e) {
  std::cerr << "tacc_eval: " << e.message << "\n";
  return exit_code(e);
}

int run_matrix(const Flags& flags, int argc, char** argv) {
  auto spec = trainer::load_matrix(*flags.get("matrix"));
  if (!spec) return fail(spec.error());
  if (flags.has("seeds")) {
    auto range = flags.get_seed_range("seeds", "");
    if (!range) return usage_error(range.error().message);
    std::tie(spec->first_seed, spec->last_seed) = *range;
  }
  auto threads = flags.get_int("threads", 2, 1, 256);
  if (!threads) return usage_error(threads.error().message);
  std::vector<trainer::MatrixEpisode> episodes;
  idl::MatrixResult result =
      trainer::run_matrix(*spec, static_cast<int>(*threads), &episodes, [](int done, int total) {
        if (done % 20 == 0 || done == total)
          std::fprintf(stderr, "\rtacc_eval: %d/%d matrix episodes", done, total);
      });
  std::fprintf(stderr, "\n");
  *result.mutable_provenance() = tool_provenance("tacc_eval", command_line(argc, argv));
  if (auto st = trainer::write_matrix(*flags.get("out"), result, episodes); !st)
    return fail(st.error());
  std::fputs(trainer::matrix_markdown(result).c_str(), stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  auto flags = Flags::parse(argc, argv, {"scenario", "gate", "seeds", "out", "threads", "matrix"},
                            {"greedy"});
  if (!flags) return usage_error(flags.error().message);
  if (flags->version_requested()) {
    std::cout << version_line("tacc_eval");
    return 0;
  }
  if (flags->has("matrix")) {
    if (!flags->has("out")) return usage_error("--out is required");
    for (const char* f : {"scenario", "gate", "greedy"})
      if (flags->has(f))
        return usage_error(std::string("--") + f +
                           " does not apply with --matrix (the matrix file lists its scenarios "
                           "and gates; policies are greedy unless it says \"sampled\")");
    return run_matrix(*flags, argc, argv);
  }
  for (const char* f : {"scenario", "gate", "seeds", "out"})
    if (!flags->has(f)) return usage_error(std::string("--") + f + " is required");
  trainer::EvaluationOptions options;
  auto range = flags->get_seed_range("seeds", "");
  if (!range) return usage_error(range.error().message);
  std::tie(options.first_seed, options.last_seed) = *range;
  options.gate_name = *flags->get("gate");
  auto gate = agent::parse_gate(options.gate_name == "acbba" ? "full" : options.gate_name);
  if (!gate) return usage_error(gate.error().message);
  options.gate = *gate;
  options.gate.greedy = flags->has("greedy");
  auto threads = flags->get_int("threads", 2, 1, 256);
  if (!threads) return usage_error(threads.error().message);
  options.threads = static_cast<int>(*threads);
  options.scenario_path = *flags->get("scenario");

  auto summary = trainer::evaluate(options, [](int done, int total) {
    if (done % 5 == 0 || done == total)
      std::fprintf(stderr, "\rtacc_eval: %d/%d episodes", done, total);
  });
  if (!summary) return fail(summary.error());
  std::fprintf(stderr, "\n");
  idl::Provenance& p = *summary->mutable_provenance();
  p = tool_provenance("tacc_eval", command_line(argc, argv));
  std::error_code ec;
  std::string spec = options.gate_name;
  if (spec.rfind("policy:", 0) == 0)
    spec = "policy:" + std::filesystem::absolute(spec.substr(7), ec).string();
  p.set_gate(spec);
  if (options.gate.policy) p.set_policy_checksum(options.gate.policy->checksum());
  p.set_scenario_file(std::filesystem::absolute(options.scenario_path, ec).string());
  if (auto file = agent::load_scenario_file(options.scenario_path))
    p.set_scenario_digest(agent::fnv1a_hex(file->SerializeAsString()));
  if (auto st = trainer::write_summary(*flags->get("out"), *summary); !st) return fail(st.error());
  std::fputs(trainer::summary_table(*summary).c_str(), stdout);
  return 0;
}
