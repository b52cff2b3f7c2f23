// One emulation run: the frame engine on a clock, writing the run directory.
#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "agent/common/status.hpp"
#include "agent/scenario/scenario.hpp"
#include "channel_emulator/engine/node_host.hpp"
#include "channel_emulator/record/frame_observer.hpp"
#include "idl/provenance.pb.h"
#include "idl/run_summary.pb.h"

namespace tacc::channel {

enum class ClockMode { kVirtual, kRealtime };

struct EmulationOptions {
  std::filesystem::path out;
  uint64_t seed = 1;
  ClockMode clock = ClockMode::kVirtual;
  double realtime_scale = 1.0;  // emulated seconds per wall-clock second (realtime clock)
  int frames = 0;               // 0: the scenario's episode_frames
  bool quiet = false;           // no progress line on stderr
  // What made the run (tool, version, command line, gate, policy, scenario file); the run adds
  // the scenario digest and the seed and records it in record.pb's header and summary.json.
  idl::Provenance provenance;
  // How the DDS nodes started (before the first frame), for summary.json; empty without them.
  idl::StartupFigures startup;
  bool lookahead = true;  // the DDS hosts' frame protocol, for summary.json's frame_protocol
  // Told the header and every frame as it is written (the live view); null: none. It must
  // outlive the run and never block (channel_emulator/record/frame_observer.hpp).
  FrameObserver* observer = nullptr;
};

// --nodes: "process" (every agent a tacc_agent), "virtual" (all inside the channel),
// "mixed:K" (agents 0..K-1 processes, the rest virtual), "scenario" (each agent's `node` field).
Result<std::vector<agent::NodeKind>> parse_node_kinds(const std::string& spec,
                                                      const agent::Scenario& s);

// Runs the episode over `hosts` (which together serve every node). Stops early when `stop`
// becomes true: the frame under way when it did is not recorded (its nodes may have been stopped
// by the same signal; counting their silence would mark healthy nodes lost), so the summary is of
// the frames completed before, and says it was interrupted. The summary's verdict judges the run
// against default_verdict_bounds() (channel_emulator/metrics/run_verdict.hpp).
Result<idl::RunSummary> run_emulation(const agent::Scenario& scenario,
                                      const EmulationOptions& options,
                                      const std::vector<agent::NodeKind>& kinds,
                                      std::vector<std::unique_ptr<NodeHost>> hosts,
                                      const std::atomic<bool>* stop = nullptr);

}  // namespace tacc::channel
