// tacc_channel: the TDMA channel emulator and environment of one swarm. Hosts the virtual
// nodes, relays the process and remote nodes' bids over DDS, and writes the run directory.
// Exit codes: 0 done, 2 bad flags or scenario, 1 runtime failure, 130 interrupted.
#include <csignal>
#include <cstdio>
#include <iostream>

#include "agent/common/cli_flags.hpp"
#include "channel_emulator/dds/channel_dds.hpp"
#include "channel_emulator/engine/emulation.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

constexpr const char* kUsage =
    "usage: tacc_channel --scenario FILE --out DIR [--seed N] [--nodes "
    "process|virtual|mixed:K|scenario]\n"
    "         [--clock virtual|realtime] [--scale X] [--frames N] [--domain D] [--profile XML]\n"
    "         [--barrier-timeout-ms MS] [--discovery-timeout-s S] [--run-id R]\n"
    "         [--gate always|event|random:P|policy:FILE] [--quiet]\n";

int usage_error(const std::string& what) {
  std::cerr << "tacc_channel: " << what << "\n" << kUsage;
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tacc;
  auto flags =
      Flags::parse(argc, argv,
                   {"scenario", "out", "seed", "nodes", "clock", "scale", "frames", "domain",
                    "profile", "barrier-timeout-ms", "discovery-timeout-s", "run-id", "gate"},
                   {"quiet", "help"});
  if (!flags) return usage_error(flags.error().message);
  if (flags->has("help")) {
    std::cout << kUsage;
    return 0;
  }
  if (!flags->has("scenario") || !flags->has("out"))
    return usage_error("--scenario and --out are required");
  auto file = agent::load_scenario_file(*flags->get("scenario"));
  if (!file) {
    std::cerr << "tacc_channel: " << file.error().message << "\n";
    return 2;
  }
  auto seed = flags->get_uint64("seed", file->seed());
  auto frames = flags->get_int("frames", 0, 0, 10'000'000);
  auto scale = flags->get_double("scale", 1.0, 1e-3, 1e6);
  auto domain = flags->get_int("domain", 0, 0, 232);
  auto barrier = flags->get_int("barrier-timeout-ms", 2000, 1, 3'600'000);
  auto discovery = flags->get_double("discovery-timeout-s", 20.0, 0.1, 3600);
  if (auto e = first_error(seed, frames, scale, domain, barrier, discovery)) return usage_error(*e);
  auto resolved = agent::resolve_scenario(*file, *seed);
  if (!resolved) {
    std::cerr << "tacc_channel: " << *flags->get("scenario") << ": invalid scenario:\n"
              << resolved.error().message << "\n";
    return 2;
  }
  const agent::Scenario& s = *resolved;
  auto kinds = channel::parse_node_kinds(flags->get_or("nodes", "scenario"), s);
  if (!kinds) return usage_error(kinds.error().message);
  auto gate = agent::parse_gate(flags->get_or("gate", "always"));  // for the virtual nodes
  if (!gate) return usage_error(gate.error().message);

  channel::EmulationOptions eo;
  eo.out = *flags->get("out");
  eo.seed = *seed;
  eo.frames = static_cast<int>(*frames);
  eo.realtime_scale = *scale;
  eo.quiet = flags->has("quiet");
  const std::string clock = flags->get_or("clock", "virtual");
  if (clock == "realtime")
    eo.clock = channel::ClockMode::kRealtime;
  else if (clock != "virtual")
    return usage_error("--clock: must be virtual or realtime, got '" + clock + "'");

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  std::vector<int> virtual_nodes, dds_nodes;
  for (int a = 0; a < s.num_agents(); ++a)
    ((*kinds)[a] == agent::NodeKind::kVirtual ? virtual_nodes : dds_nodes).push_back(a);
  std::vector<std::unique_ptr<channel::NodeHost>> hosts;
  try {
    if (!dds_nodes.empty()) {
      channel::DdsHostOptions ho;
      ho.domain = static_cast<int>(*domain);
      ho.profile = flags->get_or("profile", "");
      ho.barrier_timeout = std::chrono::milliseconds(*barrier);
      ho.discovery_timeout = std::chrono::duration<double>(*discovery);
      ho.seed = *seed;
      ho.frames = static_cast<int>(*frames);
      ho.realtime = eo.clock == channel::ClockMode::kRealtime;
      auto run_id = flags->get_uint64("run-id", 0);
      if (!run_id) return usage_error(run_id.error().message);
      ho.run_id = *run_id;
      auto host = channel::make_dds_host(s, dds_nodes, ho, &g_stop);
      if (!host) {
        std::cerr << "tacc_channel: " << host.error().message << "\n";
        return 1;
      }
      hosts.push_back(std::move(*host));
    }
    if (!virtual_nodes.empty())
      hosts.push_back(std::make_unique<channel::VirtualHost>(s, virtual_nodes, *seed, *gate));
    auto summary = channel::run_emulation(s, eo, *kinds, std::move(hosts), &g_stop);
    if (!summary) {
      std::cerr << "tacc_channel: " << summary.error().message << "\n";
      return 1;
    }
    std::printf(
        "tacc_channel: %s: %d frames, converged=%s t*=%d conflicts=%.3f reward=%.4f "
        "overhead=%.1f B/frame lost_nodes=%d -> %s/summary.json\n",
        s.name.c_str(), summary->steps_run(), summary->converged() ? "yes" : "no",
        summary->convergence_step(), summary->metrics().conflict_ratio(),
        summary->metrics().total_reward(), summary->metrics().overhead_bytes_per_step(),
        summary->lost_nodes_size(), eo.out.c_str());
  } catch (const std::exception& e) {
    std::cerr << "tacc_channel: " << e.what() << "\n";
    return 1;
  }
  return g_stop ? 130 : 0;
}
