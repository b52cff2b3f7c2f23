// The TDMA medium access of one swarm: Table I frames (64 slots of 345 us, MTU 1000 bits).
//
// A message of B bits takes ceil(B / MTU) consecutive slots of one frame; it is never split
// across frames. Each agent has a bounded FIFO queue of messages waiting for slots.
// Discipline: rotating round-robin over backlogged agents, one whole message per turn. Each frame
// the scheduler visits agents in id order starting one place further than the frame before; on
// its turn an agent's head message is granted if it fits in the slots left, otherwise the agent
// waits for the next frame (no overtaking within its queue); turns repeat until a full pass
// grants nothing. Over frames every backlogged agent gets the same number of turns.
// Not thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

#include "agent/scenario/parameters.hpp"

namespace tacc::channel {

struct TdmaOptions {
  int slots_per_frame = agent::default_int(agent::Param::kSlotsPerFrame);
  int mtu_bits = agent::default_int(agent::Param::kMtuBits);
  // messages per agent, including the one at the head
  int queue_capacity = agent::default_int(agent::Param::kQueueCapacity);
};

struct TdmaGrant {
  int sender = 0;
  int first_slot = 0;
  int num_slots = 0;
  int enqueued_frame = 0;
  int queue_delay_frames = 0;  // frames spent waiting before this one
  std::vector<uint8_t> bytes;  // empty for a message offered by its size (enqueue_size)
  size_t num_bytes = 0;        // the message's size
};

enum class EnqueueResult { kQueued, kDroppedQueueFull, kDroppedOversized };

struct TdmaStats {
  int64_t enqueued = 0;
  int64_t granted = 0;
  int64_t dropped_queue_full = 0;
  int64_t dropped_oversized = 0;  // needs more slots than a frame has
  int64_t slots_used = 0;
  int64_t queue_delay_frames = 0;  // summed over granted messages
};

class TdmaScheduler {
 public:
  TdmaScheduler(int num_agents, const TdmaOptions& options);

  // Slots a message of `bytes` bytes needs: ceil(8 * bytes / MTU), at least 1.
  int slots_for(size_t bytes) const;
  // Offers a message at `frame`; a full queue drops the new message (drop-tail).
  EnqueueResult enqueue(int frame, int sender, std::vector<uint8_t> bytes);
  // The same for a message of `num_bytes` bytes that the caller keeps (its grant has no bytes).
  EnqueueResult enqueue_size(int frame, int sender, size_t num_bytes);
  // Grants this frame's slots; granted messages leave their queues.
  std::vector<TdmaGrant> schedule(int frame);
  // The same into *grants (cleared first), reusing its storage.
  void schedule(int frame, std::vector<TdmaGrant>* grants);

  int queued(int sender) const { return static_cast<int>(queues_[sender].size()); }
  int total_queued() const;
  const TdmaStats& stats() const { return stats_; }
  const TdmaOptions& options() const { return options_; }

 private:
  struct Pending {
    int frame;
    std::vector<uint8_t> bytes;
    size_t num_bytes;
  };
  TdmaOptions options_;
  std::vector<std::deque<Pending>> queues_;
  int next_start_ = 0;
  TdmaStats stats_;
  std::vector<char> blocked_;  // schedule(): kept for its memory
};

}  // namespace tacc::channel
