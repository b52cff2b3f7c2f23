// Conversions between the node's frame data and the DDS wire types (idl/tacc_dds.idl; topics,
// codes and bounds in agent/dds/contract.hpp), for both ends: tacc_agent writes Uplinks and reads
// Downlinks, the channel the other way round.
// Conversions from a received sample check every length and offset: a malformed sample becomes
// an error, never an out-of-bounds read.
#pragma once

#include <string>
#include <vector>

#include "agent/common/status.hpp"
#include "agent/dds/contract.hpp"
#include "agent/node/agent_node.hpp"
#include "idl/dds/tacc_dds.h"

namespace tacc::agent {

// Fails if the message is larger than the wire type carries.
Status to_wire(const NodeFrameOutput& out, uint64_t run_id, uint32_t episode, dds::Uplink* sample);
NodeFrameOutput from_wire(const dds::Uplink& sample);

// The lookahead claim of an uplink. Its idle round ends beyond the wire bound are dropped (the
// claim stays true: it then ends at the first one dropped).
void to_wire(const Lookahead& claim, dds::Uplink* sample);
// The claim of a received uplink for `frame` of an episode of `frames` frames, checked:
// frame < next_act_frame <= max(frames, frame + 1), idle round ends strictly increasing inside
// (frame, next_act_frame). Fails with the reason (a claim that goes backwards, beyond the
// episode, or lists a round end outside it).
Result<Lookahead> claim_from_wire(const dds::Uplink& sample, int frames);

Status to_wire(const std::vector<ReceivedMessage>& deliveries, const ChannelFeedback& feedback,
               int node, int frame, uint64_t run_id, uint32_t episode, dds::Downlink* sample);
ChannelFeedback feedback_from_wire(const dds::Downlink& sample);
Result<std::vector<ReceivedMessage>> from_wire(const dds::Downlink& sample);

// One gate decision as an Experience sample (kind decision); `sequence_number` and run fields by
// the caller.
void to_wire(const GateDecision& d, int node, uint32_t episode, uint64_t policy_version,
             dds::Experience* sample);
// The decision in a received Experience sample, checked: kind decision, an observation of
// kObservationSize finite features in [0, 1], a log-probability <= 0, bytes within the wire
// bound, a frame >= 1. Fails with the reason.
Result<GateDecision> decision_from_wire(const dds::Experience& sample);

}  // namespace tacc::agent
