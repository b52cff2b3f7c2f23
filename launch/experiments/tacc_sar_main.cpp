// tacc_sar: the paper's search-and-rescue study (section V, Fig. 5): per budget, ACBBA and TACC
// as agent processes on the realtime clock, the allocation at the cut flown, the table and the
// pictures (launch/experiments/sar_study.hpp).
// The flags, their descriptions and defaults: launch/experiments/experiment_flags.cpp (--help).
// Exit codes: 0 done, 2 bad input, 1 a run failed (also a run that could not do its job: every
// node lost, the realtime clock fell behind; the tables are written and say so), 130 interrupted.
#include <signal.h>

#include <cstdio>
#include <iostream>

#include "agent/common/cli_flags.hpp"
#include "agent/common/version.hpp"
#include "launch/experiments/experiment_flags.hpp"
#include "launch/experiments/sar_study.hpp"
#include "launch/process/processes.hpp"

namespace {

int usage_error(const std::string& what) {
  std::cerr << "tacc_sar: " << what << "\n" << tacc::launch::sar_tool_flags().usage();
  return 2;
}

}  // namespace

static int tool_main(int argc, char** argv) {
  using namespace tacc;
  auto flags = Flags::parse(argc, argv, launch::sar_tool_flags());
  if (!flags) return usage_error(flags.error().message);
  if (flags->version_requested()) {
    std::cout << version_line("tacc_sar");
    return 0;
  }
  if (flags->help_requested()) {
    std::cout << launch::sar_tool_flags().help();
    return 0;
  }
  auto o = launch::sar_options(*flags);
  if (!o) return usage_error(o.error().message);
  o->report = [](const std::string& l) { std::fprintf(stderr, "tacc_sar: %s\n", l.c_str()); };
  o->command_line = command_line(argc, argv);

  auto study = launch::SarStudy::create(*o);
  if (!study) {
    const Error& e = study.error();
    if (e.message.rfind("--", 0) == 0) return usage_error(e.message);  // --gate: the policy
    std::cerr << "tacc_sar: " << e.message << "\n";
    return exit_code(e);
  }
  const auto& interrupted = launch::catch_signals({SIGINT, SIGTERM});
  const Status st = (*study)->run(&interrupted);  // problems reported
  // The tables also when some runs failed: they say which and why.
  if (!st && (*study)->markdown().empty()) return exit_code(st.error());
  std::cout << (*study)->markdown();
  std::fprintf(stderr, "tacc_sar: %s/sar.{csv,md}%s\n", (*study)->out_dir().c_str(),
               (*study)->pictures_drawn()
                   ? ", paths_*.png, schedule_*.png"
                   : " (pictures not drawn: gnuplot missing or failed, see pictures.log)");
  return st ? 0 : exit_code(st.error());
}

int main(int argc, char** argv) { return tacc::guarded_main("tacc_sar", argc, argv, tool_main); }
