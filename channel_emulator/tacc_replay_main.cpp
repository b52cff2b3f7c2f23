// tacc_replay: re-reads a run's record.pb and recomputes frames.csv and summary.json from it
// alone. Exit codes: 0 done, 2 bad flags or a record that cannot be opened or is corrupt, 1 the
// output cannot be written. With --serve the replay's frames are then served on 127.0.0.1 (the
// live view, stepping and playing them) until interrupted, and the exit code stays 0.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>

#include "agent/common/version.hpp"
#include "channel_emulator/live/live_view.hpp"
#include "channel_emulator/metrics/run_verdict.hpp"
#include "channel_emulator/record/replay_flags.hpp"
#include "channel_emulator/record/run_output.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

int fail(const tacc::Error& e) {
  std::cerr << "tacc_replay: " << e.message << "\n";
  return tacc::exit_code(e);
}

}  // namespace

static int tool_main(int argc, char** argv) {
  auto options = tacc::channel::parse_replay_flags(argc, argv);
  if (!options) return fail(options.error());
  if (options->version) {
    std::cout << tacc::version_line("tacc_replay");
    return 0;
  }
  if (options->help) {
    std::cout << tacc::channel::replay_tool_flags().help();
    return 0;
  }
  std::unique_ptr<tacc::channel::LiveView> live;
  if (options->serve) {  // bound first: a port in use is a bad flag, before any work
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    auto view = tacc::channel::LiveView::start(*options->serve, tacc::channel::LiveMode::kReplay);
    if (!view) return fail(view.error());
    live = std::move(*view);
  }
  auto s = tacc::channel::replay_record(options->record, options->out,
                                        live ? live->observer() : nullptr);
  if (!s) return fail(s.error());
  std::printf("replayed %d frames: converged=%s t*=%d conflicts=%.3f valid=%s -> %s/summary.json\n",
              s->steps_run(), s->converged() ? "yes" : "no", s->convergence_step(),
              s->metrics().conflict_ratio(), s->valid() ? "yes" : "no", options->out.c_str());
  std::fflush(stdout);
  std::cerr << tacc::channel::verdict_lines(*s, "tacc_replay: ");
  if (live) {
    std::cerr << "tacc_replay: live view on " << live->url() << " until interrupted" << std::endl;
    live->serve_until(g_stop);
  }
  return 0;  // the replay did its job; the run's verdict is in the summary
}

int main(int argc, char** argv) { return tacc::guarded_main("tacc_replay", argc, argv, tool_main); }
