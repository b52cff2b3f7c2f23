// tacc_channel: the TDMA channel emulator and environment of one swarm. Hosts the virtual
// nodes, relays the process and remote nodes' bids over DDS, and writes the run directory.
// Exit codes: 0 done, 2 bad flags or scenario, 1 runtime failure or a run that could not do its
// job (summary.json's `failed`: no node connected, every node lost, the realtime clock fell
// behind; the summary is written all the same), 130 interrupted. An invalid run's reasons are
// printed on stderr. With --serve the live view is served on 127.0.0.1 during the run and, once
// the run is over, until interrupted (the exit code is then the run's).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "agent/common/version.hpp"
#include "channel_emulator/dds/channel_flags.hpp"
#include "channel_emulator/dds/channel_run.hpp"
#include "channel_emulator/live/live_view.hpp"
#include "channel_emulator/metrics/run_verdict.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

int fail(const tacc::Error& e) {
  std::cerr << "tacc_channel: " << e.message << "\n";
  return tacc::exit_code(e);
}

}  // namespace

static int tool_main(int argc, char** argv) {
  auto options = tacc::channel::parse_channel_flags(argc, argv);
  if (!options) return fail(options.error());
  if (options->version) {
    std::cout << tacc::version_line("tacc_channel");
    return 0;
  }
  if (options->help) {
    std::cout << tacc::channel::channel_tool_flags().help();
    return 0;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::unique_ptr<tacc::channel::LiveView> live;
  if (options->serve) {
    auto view = tacc::channel::LiveView::start(*options->serve, tacc::channel::LiveMode::kLive);
    if (!view) return fail(view.error());
    live = std::move(*view);
    options->observer = live->observer();
    std::cerr << "tacc_channel: live view on " << live->url() << std::endl;
  }
  auto summary = tacc::channel::ChannelRun(*options, &g_stop).run();
  if (!summary) return fail(summary.error());
  if (summary->failed())  // not a result: no figures
    std::printf("tacc_channel: %s: %d frames, NOT A RESULT (the run failed) -> %s/summary.json\n",
                summary->scenario().c_str(), summary->steps_run(), options->out.c_str());
  else
    std::printf(
        "tacc_channel: %s: %d frames, converged=%s t*=%d conflicts=%.3f reward=%.4f "
        "overhead=%.1f B/frame lost_nodes=%d valid=%s -> %s/summary.json\n",
        summary->scenario().c_str(), summary->steps_run(), summary->converged() ? "yes" : "no",
        summary->convergence_step(), summary->metrics().conflict_ratio(),
        summary->metrics().total_reward(), summary->metrics().overhead_bytes_per_step(),
        summary->lost_nodes_size(), summary->valid() ? "yes" : "no", options->out.c_str());
  std::fflush(stdout);
  std::cerr << tacc::channel::verdict_lines(*summary, "tacc_channel: ");
  if (live && !g_stop) {
    std::cerr << "tacc_channel: the run is over; serving its frames on " << live->url()
              << " until interrupted" << std::endl;
    live->serve_until(g_stop);
    return summary->failed() ? 1 : 0;
  }
  if (g_stop) return 130;  // stopped early: the summary of the frames run, and 130
  return summary->failed() ? 1 : 0;
}

int main(int argc, char** argv) { return tacc::guarded_main("tacc_channel", argc, argv, tool_main); }
