// One tacc_channel run: the scenario resolved with the run's seed, its virtual nodes hosted in
// this process and the others (agent processes, remote nodes) over DDS, the episode on the
// chosen clock, and the run directory written (channel_emulator/record/run_output.hpp).
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "agent/common/status.hpp"
#include "agent/node/agent_node.hpp"
#include "channel_emulator/engine/emulation.hpp"
#include "idl/run_summary.pb.h"

namespace tacc::channel {

struct ChannelRunOptions {
  std::string scenario_path;       // scenario file (JSON)
  std::filesystem::path out;       // the run directory
  std::optional<uint64_t> seed;    // unset: the scenario file's
  std::string nodes = "scenario";  // which nodes are DDS nodes: parse_node_kinds()
  ClockMode clock = ClockMode::kVirtual;
  double realtime_scale = 1.0;        // emulated seconds per wall second, [1e-3, 1e6]
  int frames = 0;                     // 0: the scenario's episode_frames
  int domain = 0;                     // DDS domain, [0, 232]
  std::string profile;                // DDS profiles file; empty: the loopback-only default
  std::string interface_address;      // multi-host: the discovery server's address; empty: 127.0.0.1
  int barrier_timeout_ms = 2000;      // virtual clock: how long a frame waits for DDS nodes
  double discovery_timeout_s = 20.0;  // for the DDS nodes' hello and their episode set-up
  uint64_t run_id = 0;                // 0: accept any (agents started by hand)
  std::string security_dir;           // DDS Security (agent/dds/security.hpp); empty: none
  bool lookahead = true;              // DdsHostOptions::lookahead (--lookahead on|off)
  agent::GateOptions gate;            // of the virtual nodes
  std::string gate_spec = "always";   // --gate as given (recorded in the provenance)
  bool quiet = false;                 // no progress line
  std::optional<int> serve;           // --serve PORT: the live view's port (0: any free one)
  FrameObserver* observer = nullptr;  // told every frame (the live view); null: none
  bool help = false;                  // --help: nothing to run
  bool version = false;               // --version: nothing to run
  std::string command_line;           // argv, for the provenance of what the run writes
};

// How tacc_launch tells the channel when the run started, for summary.json's startup_s: the
// std::chrono::steady_clock (CLOCK_MONOTONIC, shared by the processes of one host) time in
// nanoseconds at which it started the run's first process. Without it (a channel started by
// hand) the run starts when ChannelRun::run() does.
inline constexpr const char* kRunStartedEnv = "TACC_RUN_STARTED_NS";

class ChannelRun {
 public:
  // `stop` (may be null; it must outlive the run) is polled: the run ends after the current frame.
  ChannelRun(const ChannelRunOptions& options, const std::atomic<bool>* stop);

  // Runs the episode once. The summary (also of a run stopped early) as written into
  // out/summary.json. Errors: kInvalidArgument / kNotFound for a scenario that does not load or
  // resolve, a --nodes that does not fit it, or frames larger than the DDS wire types carry;
  // kUnavailable for DDS; kIoError for the run directory.
  Result<idl::RunSummary> run();

 private:
  ChannelRunOptions options_;
  const std::atomic<bool>* stop_;
};

}  // namespace tacc::channel
