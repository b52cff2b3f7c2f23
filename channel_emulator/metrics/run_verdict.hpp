// The verdict of an emulation run: whether its summary is a result (RunSummary.valid, its
// invalid_reasons, and `failed` for a run that could not do its job at all). Judged from the
// summary alone, so the live channel and tacc_replay give the same verdict. The rules:
//  - failed (the tools exit 1): no node ever connected; every node was lost; on the realtime
//    clock, a frame started more than VerdictBounds.max_lag_s behind the wall clock (the run's
//    timing is the machine's load, not the scenario's: its figures are refused as a result);
//  - invalid: any of the above, a node that never connected or was lost during the run, a node
//    whose uplinks were refused for a non-finite bid, more than max_missing_share of the uplinks
//    owed missing their frame (late ones included), or an interruption before the last frame.
// A bound of 0 (a record written before the verdict existed) is not judged.
#pragma once

#include <string>
#include <vector>

#include "idl/run_summary.pb.h"

namespace tacc::channel {

// The default bounds: a realtime frame may start at most kMaxLagFrames frame periods (wall clock,
// at the run's scale) late; at most kMaxMissingShare of the uplinks may miss their frame.
inline constexpr double kMaxLagFrames = 5.0;
inline constexpr double kMaxMissingShare = 0.05;
idl::VerdictBounds default_verdict_bounds(double frame_duration_s, bool realtime,
                                          double realtime_scale);

// What the verdict needs beyond the summary's own fields.
struct RunFacts {
  // Nodes whose uplinks were refused for a non-finite bid and so missed a frame.
  std::vector<int> non_finite_bids;
};

// Sets s->valid, s->invalid_reasons and s->failed from the summary's fields (clock, steps,
// nodes, never_connected, channel figures, realtime lag, verdict_bounds) and `facts`.
void judge_run(const RunFacts& facts, idl::RunSummary* s);

// Whether a refusal reason (validate_uplink's message) is a non-finite bid.
bool is_non_finite_bid(const std::string& reason);

// Node ids as a short list: "3", "0-9", "1, 4-6, 9" (sorted, duplicates dropped).
std::string node_list(std::vector<int> nodes);

// The verdict as one line per reason, each prefixed with `prefix` ("tacc_channel: "): what the
// tools print on stderr. Empty for a valid run.
std::string verdict_lines(const idl::RunSummary& s, const std::string& prefix);

}  // namespace tacc::channel
