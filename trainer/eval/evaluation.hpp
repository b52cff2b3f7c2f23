// The evaluation of a gate (tacc_eval): episodes on a range of seeds, every node virtual, under
// the gate and under ACBBA (always-transmit, the gate `full`) on the same seeds, summarised as the
// mean and 95% CI of each metric with its change versus ACBBA (idl/eval_summary.proto).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "agent/common/status.hpp"
#include "agent/node/agent_node.hpp"
#include "idl/eval_summary.pb.h"

namespace tacc::trainer {

struct EvaluationOptions {
  std::string scenario_path;
  std::string gate_name;    // as the user gave it ("acbba", "policy:FILE"), recorded in summary
  agent::GateOptions gate;  // the gate it names (agent::parse_gate), greedy or sampled
  uint64_t first_seed = 1;  // episode seeds first_seed..last_seed, both included
  uint64_t last_seed = 1;
  int threads = 2;  // episodes at once
};

// Called after each finished seed (both episodes) with the seeds done so far and the total; from
// the worker threads, one call at a time is not guaranteed.
using EvaluationProgress = std::function<void(int done, int total)>;

// Loads and checks the scenario (errors: bad input, the scenario file's message), then runs the
// episodes and summarises them. Deterministic in the options whatever `threads`.
Result<idl::EvalSummary> evaluate(const EvaluationOptions& options,
                                  const EvaluationProgress& progress = {});

// Creates `dir` if needed and writes dir/summary.json.
Status write_summary(const std::filesystem::path& dir, const idl::EvalSummary& summary);

// The human-readable summary tacc_eval prints: a title line and one line per metric.
std::string summary_table(const idl::EvalSummary& summary);

}  // namespace tacc::trainer
