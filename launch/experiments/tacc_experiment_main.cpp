// tacc_experiment: the paper's comparison (Fig. 4) from our own runs: every method trained with
// the same budget and seed, every policy and the references evaluated on held-out seeds, the
// comparison and the training curves written (launch/experiments/experiment_run.hpp).
// The flags, their descriptions and defaults: launch/experiments/experiment_flags.cpp (--help).
// Exit codes: 0 done, 2 bad input, 1 a step failed (named), 130 interrupted.
#include <signal.h>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "agent/common/cli_flags.hpp"
#include "agent/common/version.hpp"
#include "launch/experiments/experiment_flags.hpp"
#include "launch/experiments/experiment_run.hpp"
#include "launch/process/processes.hpp"

namespace {

int usage_error(const std::string& what) {
  std::cerr << "tacc_experiment: " << what << "\n" << tacc::launch::experiment_tool_flags().usage();
  return 2;
}

}  // namespace

static int tool_main(int argc, char** argv) {
  using namespace tacc;
  auto flags = Flags::parse(argc, argv, launch::experiment_tool_flags());
  if (!flags) return usage_error(flags.error().message);
  if (flags->version_requested()) {
    std::cout << version_line("tacc_experiment");
    return 0;
  }
  if (flags->help_requested()) {
    std::cout << launch::experiment_tool_flags().help();
    return 0;
  }
  auto o = launch::experiment_options(*flags);
  if (!o) return usage_error(o.error().message);
  // The trainers and evaluations it starts record it in their provenance (TACC_LAUNCHED_BY).
  announce_launcher(command_line(argc, argv));
  o->report = [](const std::string& l) {
    std::fprintf(stderr, "tacc_experiment: %s\n", l.c_str());
  };

  auto run = launch::ExperimentRun::create(*o);
  if (!run) {
    std::cerr << "tacc_experiment: " << run.error().message << "\n";
    return exit_code(run.error());
  }
  const auto& interrupted = launch::catch_signals({SIGINT, SIGTERM});
  if (auto st = (*run)->run(&interrupted); !st) return exit_code(st.error());  // reported
  std::ifstream md((*run)->out_dir() / "comparison.md");
  std::cout << md.rdbuf();
  std::fprintf(stderr, "tacc_experiment: done in %.0f s; %s/comparison.{csv,json,md}%s\n",
               (*run)->elapsed_s(), (*run)->out_dir().c_str(),
               (*run)->curves_drawn()
                   ? ", curves.png"
                   : " (curves.png not drawn: gnuplot missing or failed, see curves.log)");
  return 0;
}

int main(int argc, char** argv) { return tacc::guarded_main("tacc_experiment", argc, argv, tool_main); }
