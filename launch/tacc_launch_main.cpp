// tacc_launch: starts one emulation run (the channel plus one tacc_agent process per process
// node), supervises it and tears everything down: on completion, on Ctrl-C / SIGTERM, and when
// the channel dies (launch/run/launch_run.hpp).
// Exit codes: the channel's (0 done), 2 bad flags or scenario, 1 failure (also a run that could not
// do its job: summary.json's `failed`), 130 interrupted. The table printed after the run says
// whether it is valid and why not.
#include <signal.h>

#include <cstdio>
#include <iostream>

#include "agent/common/cli_flags.hpp"
#include "agent/common/version.hpp"
#include "launch/run/launch_run.hpp"
#include "launch/run/summary_table.hpp"

namespace {

constexpr const char* kUsage =
    "usage: tacc_launch --scenario FILE --out DIR [--clock virtual|realtime] [--nodes "
    "process|virtual|mixed:K|scenario]\n"
    "         [--seed N] [--frames N] [--scale X] [--profile XML] [--barrier-timeout-ms MS]\n"
    "         [--discovery-timeout-s S] [--domain D] [--gate always|event|random:P|policy:FILE] "
    "[--quiet]\n";

int usage_error(const std::string& what) {
  std::cerr << "tacc_launch: " << what << "\n" << kUsage;
  return 2;
}

// The run's own checks: those that name a flag ("--nodes: ...") are followed by the usage.
int fail(const tacc::Error& e) {
  if (e.message.rfind("--", 0) == 0) return usage_error(e.message);
  std::cerr << "tacc_launch: " << e.message << "\n";
  return tacc::exit_code(e);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tacc;
  auto flags =
      Flags::parse(argc, argv,
                   {"scenario", "out", "clock", "nodes", "seed", "frames", "scale", "profile",
                    "barrier-timeout-ms", "discovery-timeout-s", "domain", "gate"},
                   {"quiet", "help"});
  if (!flags) return usage_error(flags.error().message);
  if (flags->version_requested()) {
    std::cout << version_line("tacc_launch");
    return 0;
  }
  if (flags->has("help")) {
    std::cout << kUsage;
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
