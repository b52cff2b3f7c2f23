// Runs n allocation agents in one process over a Medium, step by step (tacc_allocate's engine,
// and the oracle tests' harness). The central SGA runs here too, as the reference.
#pragma once

#include <string>
#include <vector>

#include "agent/allocation/allocation_agent.hpp"
#include "channel_emulator/medium/medium.hpp"
#include "channel_emulator/metrics/allocation_metrics.hpp"

namespace tacc::channel {

enum class AllocationAlgorithm { kSga, kCbba, kAcbba };
std::string to_string(AllocationAlgorithm a);
// "sga" | "cbba" | "acbba"; false if unknown.
// "sga", "cbba" or "acbba"; an invalid-argument error naming the choices otherwise.
Result<AllocationAlgorithm> parse_allocation_algorithm(const std::string& text);

struct RunOptions {
  AllocationAlgorithm algorithm = AllocationAlgorithm::kAcbba;
  agent::AcbbaRules acbba_rules = agent::AcbbaRules::kTotalOrder;
  int acbba_refresh_period_steps = 0;  // see AllocationOptions
  int max_steps = 0;                   // 0: the scenario's episode_frames
  // Stop before max_steps once nothing can change any more: no belief or bundle changed for
  // max_delay + 1 steps, nothing is in flight (ACBBA) or every agent agrees (CBBA), and no agent
  // has anything pending to send. Later steps would be identical, with no traffic for ACBBA;
  // the metrics count them as such (eq. 20 and t* are those of the whole episode, early stop or
  // not). ACBBA with a refresh period never stops early (it keeps refreshing).
  bool stop_when_settled = true;
};

struct StepRecord {
  int step = 0;
  int conflicted_tasks = 0;
  int64_t bytes = 0;
  int slots = 0;  // TDMA slots these messages would take: sum of ceil(8 * bytes / MTU)
  int messages = 0;
  int deliveries = 0;
};

struct RunResult {
  std::vector<agent::Bundle> bundles;  // ground truth at the end
  AllocationQuality quality;
  std::vector<StepRecord> steps;
  int episode_steps = 0;
  int steps_run = 0;  // steps simulated (< episode_steps when stopped early)
  bool converged = true;
  bool censored = false;
  int convergence_step = 0;
  int settled_step = 0;
  int64_t total_bytes = 0;               // sum of B_t over the episode (eq. 20's numerator)
  double overhead_bytes_per_step = 0.0;  // eq. 20 over the episode: total_bytes / episode_steps
  int messages_sent = 0;                 // in the steps run
  int deliveries = 0;                    // in the steps run
  int rejected_messages = 0;
  int max_conflicted_tasks = 0;
  int peak_slots_per_step = 0;  // compare with the frame's slots_per_frame
};

// Deterministic in (scenario, medium's seed, options).
RunResult run_allocation(const agent::Scenario& scenario, Medium& medium,
                         const RunOptions& options);

}  // namespace tacc::channel
