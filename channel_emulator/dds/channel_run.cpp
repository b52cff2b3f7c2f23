#include "channel_emulator/dds/channel_run.hpp"

#include <chrono>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <memory>
#include <vector>

#include "agent/common/version.hpp"
#include "agent/dds/dds_participant.hpp"
#include "channel_emulator/dds/channel_dds.hpp"
#include "channel_emulator/dds/channel_flags.hpp"
#include "channel_emulator/engine/node_host.hpp"
#include "channel_emulator/engine/run_scenario.hpp"

namespace tacc::channel {

namespace {

using Clock = std::chrono::steady_clock;

// kRunStartedEnv if it names a time not after `now`, else `now`.
Clock::time_point run_started(Clock::time_point now) {
  const char* env = std::getenv(kRunStartedEnv);
  if (!env || !*env) return now;
  char* end = nullptr;
  const long long ns = std::strtoll(env, &end, 10);
  if (*end != '\0' || ns <= 0) return now;
  const Clock::time_point t{std::chrono::nanoseconds(ns)};
  return t <= now ? t : now;
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

ChannelRun::ChannelRun(const ChannelRunOptions& options, const std::atomic<bool>* stop)
    : options_(options), stop_(stop) {}

Result<idl::RunSummary> ChannelRun::run() {
  const Clock::time_point started = run_started(Clock::now());
  auto loaded = load_run_scenario(options_.scenario_path, options_.seed);
  if (!loaded) return loaded.error();
  const agent::Scenario& s = loaded->scenario;
  const uint64_t seed = loaded->seed;
  auto kinds = parse_node_kinds(options_.nodes, s);
  if (!kinds) return channel_usage_error(kinds.error().message);

  EmulationOptions eo;
  eo.out = options_.out;
  eo.seed = seed;
  eo.frames = options_.frames;
  eo.clock = options_.clock;
  eo.realtime_scale = options_.realtime_scale;
  eo.quiet = options_.quiet;
  eo.lookahead = options_.lookahead;
  eo.observer = options_.observer;
  eo.provenance = tool_provenance("tacc_channel", options_.command_line);
  std::error_code ec;
  eo.provenance.set_scenario_file(std::filesystem::absolute(options_.scenario_path, ec).string());
  std::string gate = options_.gate_spec;
  if (gate.rfind("policy:", 0) == 0 && gate != "policy:topic")
    gate = "policy:" + std::filesystem::absolute(gate.substr(7), ec).string();
  eo.provenance.set_gate(gate);
  if (options_.gate.policy) eo.provenance.set_policy_checksum(options_.gate.policy->checksum());
  std::vector<int> virtual_nodes, dds_nodes;
  for (int a = 0; a < s.num_agents(); ++a)
    ((*kinds)[a] == agent::NodeKind::kVirtual ? virtual_nodes : dds_nodes).push_back(a);
  std::vector<std::unique_ptr<NodeHost>> hosts;
  try {
    if (!dds_nodes.empty()) {
      DdsHostOptions ho;
      ho.domain = options_.domain;
      ho.profile = options_.profile;
      ho.interface_address = options_.interface_address;
      ho.barrier_timeout = std::chrono::milliseconds(options_.barrier_timeout_ms);
      ho.discovery_timeout = std::chrono::duration<double>(options_.discovery_timeout_s);
      ho.seed = seed;
      ho.frames = options_.frames;
      ho.realtime = options_.clock == ClockMode::kRealtime;
      ho.run_id = options_.run_id;
      ho.security_dir = options_.security_dir;
      ho.lookahead = options_.lookahead;
      auto mode = agent::discovery_mode(options_.profile);
      if (!mode) return mode.error();
      auto host = DdsHost::connect(s, dds_nodes, ho, stop_);
      if (!host) return host.error();
      eo.startup.set_connected_s(seconds_since(started));
      if (auto st = (*host)->begin_episode(s, 0, seed); !st) return st.error();
      eo.startup.set_ready_s(seconds_since(started));
      eo.startup.set_dds_nodes(static_cast<int>(dds_nodes.size()));
      // With DDS Security the star is simple discovery over unicast (agent/dds/discovery.hpp).
      eo.startup.set_discovery(*mode != agent::DiscoveryMode::kServer ? "profile"
                               : options_.security_dir.empty()        ? "server"
                                                                      : "unicast-star");
      hosts.push_back(std::move(*host));
    }
    if (!virtual_nodes.empty()) {
      if (options_.gate.kind == agent::GateKind::kPolicy && !options_.gate.policy)
        return Error::invalid_argument(
            "--gate policy:topic: virtual nodes need a policy file (--gate policy:FILE); the "
            "weights topic is followed by tacc_agent processes");
      hosts.push_back(std::make_unique<VirtualHost>(s, virtual_nodes, seed, options_.gate));
    }
    return run_emulation(s, eo, *kinds, std::move(hosts), stop_);
  } catch (const std::exception& e) {
    return Error::unavailable(e.what());
  }
}

}  // namespace tacc::channel
