// One tacc_allocate run: n allocation agents in one process over an ideal or lossy medium, or the
// central SGA reference (allocation_runner.hpp), and its summary (idl/run_summary.proto).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "agent/common/status.hpp"
#include "agent/scenario/scenario.hpp"
#include "channel_emulator/engine/allocation_runner.hpp"
#include "idl/run_summary.pb.h"

namespace tacc::channel {

enum class MediumKind { kIdeal, kLossy };

struct AllocationRunOptions {
  std::string scenario_path;     // scenario file (JSON)
  std::filesystem::path out;     // DIR: scenario.json and summary.json
  RunOptions run;                // algorithm, ACBBA rules and refresh, steps, early stop
  std::optional<uint64_t> seed;  // unset: the scenario file's
  MediumKind medium = MediumKind::kIdeal;
  double loss = 0.2;                    // lossy: per (message, receiver), [0, 1]
  int max_delay_steps = 3;              // lossy: [1, 1000]
  std::optional<uint64_t> medium_seed;  // lossy; unset: the seed
  bool help = false;                    // --help: nothing to run
  bool version = false;                 // --version: nothing to run
  std::string command_line;             // argv, for the summary's provenance
};

// The summary of a run: what it ran (the medium: "none (centralised)" for SGA), its result, each
// agent's path with arrival times and score, and `wall_time_s`; valid (an allocation alone has
// nothing to lose). The provenance is AllocationRun's.
idl::RunSummary make_allocation_summary(const agent::Scenario& scenario, const RunOptions& run,
                                        const std::string& medium, uint64_t seed,
                                        const RunResult& result, double wall_time_s);

class AllocationRun {
 public:
  explicit AllocationRun(const AllocationRunOptions& options);

  // Resolves the scenario, runs it and writes the run directory (write_allocation_summary), the
  // summary with its provenance (command line, version, scenario file and digest, seed).
  // The summary written. Errors: kNotFound / kInvalidArgument for a scenario that does not load
  // or resolve; kIoError for the directory.
  Result<idl::RunSummary> run();

 private:
  AllocationRunOptions options_;
};

}  // namespace tacc::channel
