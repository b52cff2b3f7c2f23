// The paper's comparison (Fig. 4) from our own runs, as tacc_experiment runs it: trains every
// method on the scenario with the same budget (iterations x episodes per iteration) and seed
// (tacc_trainer, one method after another), evaluates each policy and the untrained references
// (acbba: always-transmit, event) on held-out seeds (tacc_eval), and writes the comparison
// (launch/experiments/comparison_writer.hpp) and the training curves. Each learned gate is
// evaluated greedily (row <method>: the more likely action, as deployed) and sampled (row
// <method>-sampled: as it was trained).
//   DIR/train/<method>/  tacc_trainer's run (trainer.log its output)
//   DIR/eval/<row>/summary.json, DIR/eval/<row>.log  tacc_eval's
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "agent/common/cli_flags.hpp"
#include "agent/common/status.hpp"
#include "launch/experiments/experiment_methods.hpp"

namespace tacc::launch {

struct ExperimentOptions {
  std::string scenario;       // the scenario file (required)
  std::filesystem::path out;  // the experiment's directory (required)
  int64_t iterations = 70;
  int64_t episodes_per_iteration = 4;
  uint64_t seed = 1;                // every method's training seed
  std::string eval_seeds = "1-20";  // "A-B", as tacc_eval --seeds takes it
  std::vector<Method> methods = all_methods();
  std::string reward = "conflicts";  // eq3 | conflicts
  double cost_limit_bytes = 150;
  int64_t threads = 2;  // --threads of every tacc_trainer and tacc_eval run
  // The learning flags given (--actor-hidden N, --clip E, ...; trainer/training/training_flags.hpp),
  // checked, passed on to every tacc_trainer run as they were written.
  std::vector<std::string> learning_args;
  // Where tacc_trainer and tacc_eval are; empty: next to the running program.
  std::filesystem::path bin_dir;
  // Progress and problems, one line each; empty: log::info("experiment", ...).
  std::function<void(const std::string&)> report;
};

// tacc_experiment's flags (scenario, out, iterations, episodes-per-iteration, seed, eval-seeds,
// methods, reward, cost-limit-bytes, threads, the learning flags; smoke: 3 x 2 episodes, seeds 1-3 unless given) as options,
// every flag checked. Errors are the flags'; --scenario and --out are required. `report` is left
// empty.
Result<ExperimentOptions> experiment_options(const Flags& flags);

class ExperimentRun {
 public:
  // Loads and validates the scenario and creates the directories. Bad input is invalid
  // argument, not found or corruption; a directory that cannot be made an I/O error.
  static Result<std::unique_ptr<ExperimentRun>> create(const ExperimentOptions& options);

  // Trains, evaluates and writes. `interrupted` becoming non-zero stops it (the step under way
  // gets SIGINT: the trainer checkpoints). Problems have been reported (options.report) when it
  // returns: interrupted, or unavailable (a step failed, named). Call once.
  Status run(const std::atomic<int>* interrupted);

  bool curves_drawn() const { return curves_; }  // gnuplot drew curves.png
  double elapsed_s() const;                      // since run() began
  const std::filesystem::path& out_dir() const { return out_; }

 private:
  ExperimentRun() = default;
  void report(const std::string& line) const;
  // Runs a step to completion (output to `log`); its exit code, or -1.
  int run_step(const std::vector<std::string>& args, const std::filesystem::path& log) const;

  ExperimentOptions options_;
  std::string scenario_name_;
  std::filesystem::path scenario_path_, out_;
  const std::atomic<int>* interrupted_ = nullptr;
  std::chrono::steady_clock::time_point t0_;
  bool curves_ = false;
};

}  // namespace tacc::launch
