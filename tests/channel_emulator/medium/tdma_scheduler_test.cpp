#include "channel_emulator/medium/tdma_scheduler.hpp"

#include <gtest/gtest.h>

#include <map>

namespace tacc::channel {
namespace {

std::vector<uint8_t> bytes(size_t n) { return std::vector<uint8_t>(n, 0xAB); }

TEST(TdmaScheduler, SlotAccountingToTheBit) {
  TdmaScheduler s(2, {});
  EXPECT_EQ(s.slots_for(0), 1);
  EXPECT_EQ(s.slots_for(125), 1);  // 1000 bits: exactly one MTU
  EXPECT_EQ(s.slots_for(126), 2);  // 1008 bits
  EXPECT_EQ(s.slots_for(250), 2);  // 2000 bits
  EXPECT_EQ(s.slots_for(251), 3);
  EXPECT_EQ(s.slots_for(8000), 64);  // a whole frame
  TdmaScheduler odd(1, {64, 999, 4});
  EXPECT_EQ(odd.slots_for(125), 2);  // 1000 bits over a 999-bit MTU
}

TEST(TdmaScheduler, GrantsConsecutiveSlotsAndDefersWhatDoesNotFit) {
  TdmaScheduler s(3, {});
  ASSERT_EQ(s.enqueue(1, 0, bytes(4000)), EnqueueResult::kQueued);  // 32 slots
  ASSERT_EQ(s.enqueue(1, 1, bytes(3000)), EnqueueResult::kQueued);  // 24 slots
  ASSERT_EQ(s.enqueue(1, 2, bytes(2000)), EnqueueResult::kQueued);  // 16 slots: does not fit
  auto g = s.schedule(1);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].sender, 0);
  EXPECT_EQ(g[0].first_slot, 0);
  EXPECT_EQ(g[0].num_slots, 32);
  EXPECT_EQ(g[1].sender, 1);
  EXPECT_EQ(g[1].first_slot, 32);
  EXPECT_EQ(g[1].num_slots, 24);
  EXPECT_EQ(s.queued(2), 1);
  auto next = s.schedule(2);
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(next[0].sender, 2);
  EXPECT_EQ(next[0].queue_delay_frames, 1);
  EXPECT_EQ(s.stats().slots_used, 72);
  EXPECT_EQ(s.stats().queue_delay_frames, 1);
}

TEST(TdmaScheduler, QueuesAreBoundedAndOversizedMessagesDropped) {
  TdmaScheduler s(1, {64, 1000, 2});
  EXPECT_EQ(s.enqueue(1, 0, bytes(10)), EnqueueResult::kQueued);
  EXPECT_EQ(s.enqueue(1, 0, bytes(10)), EnqueueResult::kQueued);
  EXPECT_EQ(s.enqueue(1, 0, bytes(10)), EnqueueResult::kDroppedQueueFull);
  EXPECT_EQ(s.enqueue(1, 0, bytes(8001)), EnqueueResult::kDroppedOversized);  // 65 slots
  EXPECT_EQ(s.stats().dropped_queue_full, 1);
  EXPECT_EQ(s.stats().dropped_oversized, 1);
  EXPECT_EQ(s.queued(0), 2);
}

// Four agents always backlogged with 20-slot messages: 3 fit per frame. Over 400 frames the
// rotating start gives each agent the same number of grants (300 each).
TEST(TdmaScheduler, RotatingRoundRobinIsFair) {
  TdmaScheduler s(4, {64, 1000, 4});
  std::map<int, int> grants;
  for (int f = 1; f <= 400; ++f) {
    for (int a = 0; a < 4; ++a)
      while (s.queued(a) < 2) s.enqueue(f, a, bytes(2500));
    for (const auto& g : s.schedule(f)) ++grants[g.sender];
  }
  for (int a = 0; a < 4; ++a) EXPECT_EQ(grants[a], 300) << a;
}

TEST(TdmaScheduler, SmallMessagesShareAFrameOneTurnEach) {
  TdmaScheduler s(2, {});
  for (int i = 0; i < 3; ++i) s.enqueue(1, 0, bytes(100));
  s.enqueue(1, 1, bytes(100));
  auto g = s.schedule(1);
  ASSERT_EQ(g.size(), 4u);
  EXPECT_EQ(g[0].sender, 0);  // frame 1 starts at agent 0
  EXPECT_EQ(g[1].sender, 1);  // then agent 1's turn
  EXPECT_EQ(g[2].sender, 0);
  EXPECT_EQ(g[3].first_slot, 3);
}

}  // namespace
}  // namespace tacc::channel
