// tacc_agent: one UAV as its own process. Binds an AgentNode to DDS: it answers every Downlink
// of the channel with one Uplink, for the whole episode; then it exits, or (--episodes N, or 0
// for as many as the channel starts until it shuts the swarm down) waits for the next episode.
// A policy gate also follows the trainer's weights topic: between episodes it swaps to the
// newest valid PolicyWeights (a bad sample is refused with the reason and the old policy stays),
// and waits for the version the episode start asks for. With --experience it publishes every
// gate decision, numbered, on the experience topic, and an episode end with the count.
// Exit codes: 0 episodes done or stopped, 2 bad flags, scenario or episode mismatch,
// 1 DDS failure, a silent channel or missing weights, 130 interrupted.
#include <atomic>
#include <csignal>
#include <iostream>

#include "agent/common/version.hpp"
#include "agent/dds/agent_client.hpp"
#include "agent/dds/agent_flags.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

int fail(const tacc::Error& e) {
  if (e.code != tacc::Code::kInterrupted) std::cerr << "tacc_agent: " << e.message << "\n";
  return tacc::exit_code(e);
}

}  // namespace

static int tool_main(int argc, char** argv) {
  auto options = tacc::agent::parse_agent_flags(argc, argv);
  if (!options) return fail(options.error());
  if (options->version) {
    std::cout << tacc::version_line("tacc_agent");
    return 0;
  }
  if (options->help) {
    std::cout << tacc::agent::agent_tool_flags().help();
    return 0;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  tacc::agent::AgentClient client(*options, &g_stop);
  if (auto st = client.run(); !st) return fail(st.error());
  return 0;
}

int main(int argc, char** argv) { return tacc::guarded_main("tacc_agent", argc, argv, tool_main); }
