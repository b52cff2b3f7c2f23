// tacc_eval: evaluates a gate on a range of episode seeds (all nodes virtual) against ACBBA with
// always-transmit on the same seeds, and writes DIR/summary.json with the mean and 95% CI of
// conflict ratio, overhead (bytes per frame), convergence time (frames and ms) and total reward,
// each with its change versus ACBBA in percent (trainer/eval/evaluation.hpp); or, with
// --matrix FILE, the hold-out matrix of FILE (trainer/eval/matrix.hpp) into
// DIR/matrix.{json,csv,md} and DIR/episodes.csv. The flags: trainer/eval/eval_flags.cpp
// (--help). Exit codes: 0 done, 2 bad input, 1 I/O failure.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <string>
#include <tuple>

#include "agent/common/version.hpp"
#include "agent/node/agent_node.hpp"
#include "trainer/eval/eval_flags.hpp"
#include "trainer/eval/evaluation.hpp"
#include "trainer/eval/matrix.hpp"

namespace {

using namespace tacc;

int fail(const Error& e) {
  std::cerr << "tacc_eval: " << e.message << "\n";
  return exit_code(e);
}

// "tacc_eval: done/total episodes": redrawn with '\r' on a terminal (every 5 seeds); into a log
// or a pipe a plain line at about every tenth of the way, so a log gets at most 11 lines.
class Progress {
 public:
  explicit Progress(bool terminal) : terminal_(terminal) {}
  void operator()(int done, int total) {
    std::lock_guard<std::mutex> lock(mu_);
    if (terminal_) {
      if (done % 5 == 0 || done == total)
        std::fprintf(stderr, "\rtacc_eval: %d/%d episodes", done, total);
      return;
    }
    const int step = std::max(1, (total + 9) / 10);  // at most 10 lines before the last
    if (done != total && done - printed_ < step) return;
    printed_ = done;
    std::fprintf(stderr, "tacc_eval: %d/%d episodes\n", done, total);
  }
  // Ends the redrawn line.
  void finish() const {
    if (terminal_) std::fprintf(stderr, "\n");
  }

 private:
  std::mutex mu_;
  const bool terminal_;
  int printed_ = 0;
};

int run_matrix(const trainer::EvalCommand& command, int argc, char** argv) {
  auto spec = trainer::load_matrix(command.matrix_path);
  if (!spec) return fail(spec.error());
  if (command.matrix_seeds) std::tie(spec->first_seed, spec->last_seed) = *command.matrix_seeds;
  std::vector<trainer::MatrixEpisode> episodes;
  Progress progress(isatty(STDERR_FILENO) == 1);
  idl::MatrixResult result =
      trainer::run_matrix(*spec, command.matrix_threads, &episodes,
                          [&](int done, int total) { progress(done, total); });
  progress.finish();
  *result.mutable_provenance() = tool_provenance("tacc_eval", command_line(argc, argv));
  if (auto st = trainer::write_matrix(command.out, result, episodes); !st) return fail(st.error());
  std::fputs(trainer::matrix_markdown(result).c_str(), stdout);
  return 0;
}

}  // namespace

static int tool_main(int argc, char** argv) {
  auto command = trainer::parse_eval_flags(argc, argv);
  if (!command) return fail(command.error());
  if (command->version) {
    std::cout << version_line("tacc_eval");
    return 0;
  }
  if (command->help) {
    std::cout << trainer::eval_tool_flags().help();
    return 0;
  }
  if (!command->matrix_path.empty()) return run_matrix(*command, argc, argv);
  const trainer::EvaluationOptions& options = command->evaluation;
  Progress progress(isatty(STDERR_FILENO) == 1);
  auto summary = trainer::evaluate(options, [&](int done, int total) { progress(done, total); });
  progress.finish();
  if (!summary) return fail(summary.error());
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
  if (auto st = trainer::write_summary(command->out, *summary); !st) return fail(st.error());
  std::fputs(trainer::summary_table(*summary).c_str(), stdout);
  return 0;
}

int main(int argc, char** argv) { return tacc::guarded_main("tacc_eval", argc, argv, tool_main); }
