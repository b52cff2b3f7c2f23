// What a replay may believe of a record's values: every node and task id, slot and count it reads
// is checked against the record's own scenario before any of it indexes an array. The checks are
// those the live channel applies to what it records (validate_uplink, the TDMA frame), so a
// record the channel wrote always passes; anything else is refused with the frame and field
// ("frame 7: uplinks[3].path[1]: task 1000000 out of range, the scenario has 20 tasks").
#pragma once

#include "agent/common/status.hpp"
#include "agent/scenario/scenario.hpp"
#include "idl/run_record.pb.h"

namespace tacc::channel {

// Longest text a record may carry in a rejection reason, bytes.
inline constexpr int kMaxRecordReasonBytes = 4096;
// Most frames a record's header may announce: the largest tacc_channel --frames accepts (a
// scenario's own episode_frames stops at agent::kMaxEpisodeFrames).
inline constexpr uint32_t kMaxRecordFrames = 10'000'000;

// The header against the scenario it resolved to: node list, never_connected, frame count,
// clock, verdict bounds. Corruption naming the field.
Status check_header(const idl::RecordHeader& header, const agent::Scenario& scenario);

// One frame against the scenario and the header: every id in range, no node twice among the
// uplinks, bundles within capacity with distinct tasks and their path a permutation of them,
// grants inside the frame's slots and within their slots' bits, finite lag. Corruption naming
// the frame and the field.
Status check_frame(const idl::FrameRecord& frame, const agent::Scenario& scenario,
                   const idl::RecordHeader& header);

}  // namespace tacc::channel
