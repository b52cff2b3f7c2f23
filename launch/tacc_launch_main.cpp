// tacc_launch: starts one emulation run (the channel plus one tacc_agent process per process
// node), supervises it and tears everything down: on completion, on Ctrl-C / SIGTERM, and when
// the channel dies (launch/run/launch_run.hpp). Every flag is checked before any process starts
// (launch/run/launch_flags.hpp).
// Exit codes: the channel's (0 done), 2 bad flags or scenario, 1 failure (also a run that could not
// do its job: summary.json's `failed`), 130 interrupted. The table printed after the run says
// whether it is valid and why not.
#include <signal.h>

#include <cstdio>
#include <iostream>

#include "agent/common/cli_flags.hpp"
#include "agent/common/version.hpp"
#include "launch/run/launch_flags.hpp"
#include "launch/run/launch_run.hpp"
#include "launch/run/summary_table.hpp"

namespace {

int usage_error(const std::string& what) {
  std::cerr << "tacc_launch: " << what << "\n" << tacc::launch::launch_tool_flags().usage();
  return 2;
}

// The run's own checks: those that name a flag ("--nodes: ...") are followed by the usage.
int fail(const tacc::Error& e) {
  if (e.message.rfind("--", 0) == 0) return usage_error(e.message);
  std::cerr << "tacc_launch: " << e.message << "\n";
  return tacc::exit_code(e);
}

}  // namespace

static int tool_main(int argc, char** argv) {
  using namespace tacc;
  auto flags = Flags::parse(argc, argv, launch::launch_tool_flags());
  if (!flags) return usage_error(flags.error().message);
  if (flags->version_requested()) {
    std::cout << version_line("tacc_launch");
    return 0;
  }
  if (flags->help_requested()) {
    std::cout << launch::launch_tool_flags().help();
    return 0;
  }
  auto o = launch::launch_options(*flags);
  if (!o) return usage_error(o.error().message);
  o->report = [](const std::string& l) { std::fprintf(stderr, "tacc_launch: %s\n", l.c_str()); };
  o->command_line = command_line(argc, argv);

  auto run = launch::LaunchRun::create(*o);
  if (!run) return fail(run.error());
  const auto& interrupted = launch::catch_signals({SIGINT, SIGTERM, SIGHUP});
  const Status st = (*run)->run(&interrupted);  // problems reported
  // The table also of a run that failed or was interrupted: it says so, and why.
  if (!o->quiet) launch::print_summary_table((*run)->summary_path());
  return st ? 0 : exit_code(st.error());
}

int main(int argc, char** argv) { return tacc::guarded_main("tacc_launch", argc, argv, tool_main); }
