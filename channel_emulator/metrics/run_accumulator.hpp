// Turns a run's frame records into its results: one frames.csv row per frame and the final
// summary. The live channel and tacc_replay both feed it, so a replay recomputes exactly what
// the run reported, from the record alone. The paper's metrics come from EpisodeMetrics (the
// same code as the trainer's reward); this adds the channel's and the nodes' own figures, the
// run's provenance (from the record's header) and its verdict (channel_emulator/metrics/
// run_verdict.hpp).
#pragma once

#include <string>
#include <vector>

#include "agent/scenario/scenario.hpp"
#include "channel_emulator/metrics/episode_metrics.hpp"
#include "idl/run_record.pb.h"
#include "idl/run_summary.pb.h"

namespace tacc::channel {

class RunAccumulator {
 public:
  RunAccumulator(const agent::Scenario& scenario, const idl::RecordHeader& header);

  static std::string csv_header();
  // Adds one frame; returns its frames.csv row (with trailing newline).
  std::string add(const idl::FrameRecord& frame);
  // The summary after the frames added so far, with its verdict. Wall-clock fields are left for
  // the caller. A run with fewer frames than the header's is an interrupted one.
  idl::RunSummary summary() const;

  // `algorithm` of the summary for the gate spec the run's nodes were given: "acbba" (always, or
  // none recorded), "tacc" (a policy gate), "acbba+full" (always-transmit: acbba, or full as
  // records before the one spelling have it), else "acbba+<spec>" ("acbba+event",
  // "acbba+random:0.5").
  static std::string algorithm_of_gate(const std::string& gate_spec);

 private:
  const agent::Scenario& scenario_;
  idl::RecordHeader header_;
  EpisodeMetrics metrics_;
  std::vector<int> down_at_;
  std::vector<int> rounds_, transmissions_;
  std::vector<std::vector<int>> last_bundle_;
  std::vector<bool> never_connected_;
  std::vector<int> rejected_;             // per node: uplinks refused
  std::vector<std::string> down_reason_;  // per node
  std::vector<bool> non_finite_;          // per node: a non-finite bid made it miss a frame
  // add()'s per-frame scratch, kept for its memory.
  std::vector<std::string> refused_;
  std::vector<char> sent_;
  idl::ChannelFigures channel_;
  int64_t queue_delay_sum_ = 0;
  int peak_slots_ = 0;  // most TDMA slots granted in one frame
  int frames_ = 0;
  double max_lag_s_ = 0.0, final_lag_s_ = 0.0;
};

}  // namespace tacc::channel
