// What an agent transmits, and its compact binary encoding. The encoded size in bytes is exactly
// what the channel charges (B bits take ceil(B / MTU) TDMA slots).
//
// Wire format (little-endian):
//   u8  magic   0x7A
//   u8  kind    1 = ACBBA (entries with per-task timestamps), 2 = CBBA (entries + s vector)
//   u16 sender  agent id
//   u16 entries number of entries that follow
//   CBBA only:  u16 count of timestamps (== number of agents), then count x f32 s_k[m]
//               (time of k's latest information about m, in steps; 0 = never)
//   entries:    u16 task, u16 winner (0xFFFF = none), f32 bid, and for ACBBA u32 time (ticks)
// Header 6 bytes; entries 12 bytes (ACBBA) or 8 bytes (CBBA).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "agent/allocation/consensus_rules.hpp"
#include "agent/common/status.hpp"

namespace tacc::agent {

enum class Protocol : uint8_t { kAcbba = 1, kCbba = 2 };

struct BidEntry {
  int task = 0;
  int winner = kNoAgent;
  Bid bid = 0.0f;
  Tick time = 0;  // ACBBA only
};

// The entry carries exactly what `belief` holds (winner, bid, time): the identical information
// that ACBBA's rules 5, 13, 22 and 32 leave alone (decide_acbba).
inline bool same_belief(const TaskBelief& belief, const BidEntry& e) {
  return belief.winner == e.winner && belief.bid == e.bid && belief.time == e.time;
}

struct BidMessage {
  Protocol protocol = Protocol::kAcbba;
  int sender = 0;
  std::vector<BidEntry> entries;   // distinct tasks
  std::vector<double> timestamps;  // CBBA only: s_k, one per agent (steps, sent as f32)
};

inline constexpr uint8_t kBidMagic = 0x7A;
inline constexpr size_t kBidHeaderBytes = 6;
inline constexpr uint16_t kWireNoAgent = 0xFFFF;

size_t encoded_size(const BidMessage& m);
// The encoded size of a message of `entries` entries (and, for CBBA, `timestamps` timestamps).
size_t encoded_size(Protocol protocol, size_t entries, size_t timestamps);
std::vector<uint8_t> encode(const BidMessage& m);
// The same into *out (resized), reusing its storage.
void encode(const BidMessage& m, std::vector<uint8_t>* out);

// What a receiver knows about the swarm; every id in a message is checked against it.
struct DecodeLimits {
  int num_agents = 0;
  int num_tasks = 0;
};

// Decodes untrusted bytes. Never crashes; rejects, with a reason: truncated or oversized input,
// unknown magic or kind, out-of-range sender, task or winner ids, duplicate tasks, non-finite,
// negative or inconsistent bids (a winner with bid <= 0, or no winner with bid != 0), and
// non-finite or negative CBBA timestamps.
Result<BidMessage> decode(std::span<const uint8_t> bytes, const DecodeLimits& limits);

}  // namespace tacc::agent
