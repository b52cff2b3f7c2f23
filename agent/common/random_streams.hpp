// The registry of random streams: the first key of every Rng::stream(seed, {key, ...}) the
// project draws from, with what it draws and its remaining keys, in one place, so that no two
// parts share a stream by accident (the keys are checked distinct below). The values are those of
// the first releases: changing one changes every result drawn from it.
#pragma once

#include <cstdint>

namespace tacc::streams {

// Scenario resolution (agent/scenario): placements drawn from regions, keys (seed, index).
inline constexpr uint64_t kAgentStart = 0xA6E27;
inline constexpr uint64_t kTaskPosition = 0x7A5C;
// Scenario families (agent/scenario/scenario_family): the values drawn for one episode's
// scenario, keys (episode seed); one sequential stream per draw.
inline constexpr uint64_t kScenarioFamily = 0xFA5A1;
// A node's computation round length (agent/node), keys (episode seed, agent, round).
inline constexpr uint64_t kComputeFrames = 0xC0FFEE;
// A node's gate draws (agent/node), keys (episode seed, agent): one sequential stream per node.
inline constexpr uint64_t kGate = 0x6A7E;
// The link model (channel_emulator/medium/link_model), keys after the stream key: shadowing
// (episode, a, b) per link and episode, the outage process (episode, tx, rx, step index), a
// message's delivery (episode, frame, tx, rx, slot).
inline constexpr uint64_t kShadowing = 0x5AD0;
inline constexpr uint64_t kOutage = 0x0E7A;
inline constexpr uint64_t kDelivery = 0xDE11;
// tacc_allocate's lossy medium (channel_emulator/medium/medium): loss and delay are drawn from
// streams keyed (seed, step, sender, receiver) without a stream key; the reordering of a step's
// deliveries from (seed ^ kLossyReorderSalt, step, sender, sent step, receiver).
inline constexpr uint64_t kLossyReorderSalt = 0x5EED0FDE11FULL;

inline constexpr uint64_t kAll[] = {kAgentStart, kTaskPosition, kComputeFrames, kGate,
                                    kShadowing,  kOutage,       kDelivery,      kScenarioFamily};
consteval bool all_distinct() {
  for (uint64_t a : kAll) {
    int same = 0;
    for (uint64_t b : kAll) same += a == b;
    if (same != 1) return false;
  }
  return true;
}
static_assert(all_distinct(), "two random streams share a key");

}  // namespace tacc::streams
