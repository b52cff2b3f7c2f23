#include "channel_emulator/medium/tdma_scheduler.hpp"

namespace tacc::channel {

TdmaScheduler::TdmaScheduler(int num_agents, const TdmaOptions& options)
    : options_(options), queues_(num_agents) {}

int TdmaScheduler::slots_for(size_t bytes) const {
  const int64_t bits = 8 * static_cast<int64_t>(bytes);
  const int64_t slots = (bits + options_.mtu_bits - 1) / options_.mtu_bits;
  return static_cast<int>(slots < 1 ? 1 : slots);
}

EnqueueResult TdmaScheduler::enqueue(int frame, int sender, std::vector<uint8_t> bytes) {
  const size_t size = bytes.size();
  const EnqueueResult r = enqueue_size(frame, sender, size);
  if (r == EnqueueResult::kQueued) queues_[sender].back().bytes = std::move(bytes);
  return r;
}

EnqueueResult TdmaScheduler::enqueue_size(int frame, int sender, size_t num_bytes) {
  if (slots_for(num_bytes) > options_.slots_per_frame) {
    ++stats_.dropped_oversized;
    return EnqueueResult::kDroppedOversized;
  }
  auto& q = queues_[sender];
  if (static_cast<int>(q.size()) >= options_.queue_capacity) {
    ++stats_.dropped_queue_full;
    return EnqueueResult::kDroppedQueueFull;
  }
  q.push_back({frame, {}, num_bytes});
  ++stats_.enqueued;
  return EnqueueResult::kQueued;
}

std::vector<TdmaGrant> TdmaScheduler::schedule(int frame) {
  std::vector<TdmaGrant> grants;
  schedule(frame, &grants);
  return grants;
}

void TdmaScheduler::schedule(int frame, std::vector<TdmaGrant>* out) {
  std::vector<TdmaGrant>& grants = *out;
  grants.clear();
  const int n = static_cast<int>(queues_.size());
  if (n == 0) return;
  int free_slot = 0;
  std::vector<char>& blocked = blocked_;  // head did not fit: waits for the next frame
  blocked.assign(n, 0);
  const int start = next_start_;
  next_start_ = (next_start_ + 1) % n;
  bool granted_in_pass = true;
  while (granted_in_pass && free_slot < options_.slots_per_frame) {
    granted_in_pass = false;
    for (int i = 0; i < n; ++i) {
      const int a = (start + i) % n;
      auto& q = queues_[a];
      if (blocked[a] || q.empty()) continue;
      const int need = slots_for(q.front().num_bytes);
      if (free_slot + need > options_.slots_per_frame) {
        blocked[a] = 1;
        continue;
      }
      TdmaGrant g;
      g.sender = a;
      g.first_slot = free_slot;
      g.num_slots = need;
      g.enqueued_frame = q.front().frame;
      g.queue_delay_frames = frame - q.front().frame;
      g.bytes = std::move(q.front().bytes);
      g.num_bytes = q.front().num_bytes;
      q.pop_front();
      free_slot += need;
      stats_.slots_used += need;
      stats_.queue_delay_frames += g.queue_delay_frames;
      ++stats_.granted;
      grants.push_back(std::move(g));
      granted_in_pass = true;
    }
  }
}

int TdmaScheduler::total_queued() const {
  int total = 0;
  for (const auto& q : queues_) total += static_cast<int>(q.size());
  return total;
}

}  // namespace tacc::channel
