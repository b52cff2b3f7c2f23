#include "agent/allocation/allocation_agent.hpp"

#include <gtest/gtest.h>

#include "tests/agent/fixtures.hpp"

namespace tacc::agent {
namespace {

Scenario duel() { return testing::two_agents_one_task(); }

TEST(AllocationAgent, AcbbaOutbidAgentReleasesAndFallsSilent) {
  const Scenario s = duel();
  AllocationOptions o;
  AllocationAgent a0(s, 0, o), a1(s, 1, o);
  a0.compute(1);
  a1.compute(1);
  ASSERT_EQ(a0.bundle().tasks, std::vector<int>{0});
  ASSERT_EQ(a1.bundle().tasks, std::vector<int>{0});
  auto m0 = a0.outgoing(1), m1 = a1.outgoing(1);
  ASSERT_TRUE(m0 && m1);
  EXPECT_EQ(m0->entries.size(), 1u);
  EXPECT_EQ(m0->entries[0].time, 1u);
  ASSERT_TRUE(a0.receive(*m1, 2).ok());
  ASSERT_TRUE(a1.receive(*m0, 2).ok());
  a0.compute(2);
  a1.compute(2);
  EXPECT_TRUE(a0.bundle().tasks.empty());
  EXPECT_EQ(a0.beliefs()[0].winner, 1);
  EXPECT_EQ(a1.bundle().tasks, std::vector<int>{0});
  // Agent 0 updated (row 7/1) and rebroadcasts agent 1's claim; agent 1 defended (row 3: update
  // time) and rebroadcasts its own claim, stamped with step 2.
  auto r0 = a0.outgoing(2), r1 = a1.outgoing(2);
  ASSERT_TRUE(r0 && r1);
  EXPECT_EQ(r0->entries[0].winner, 1);
  EXPECT_EQ(r1->entries[0].time, 2u);
  // From here the exchange dies out: a0 hears the step-2 stamp (row 4, k|k newer: update and
  // rebroadcast), a1 hears its own claim with the older stamp (i|i, no row: leave and rebroadcast
  // own), both at step 3; at step 4 each hears the step-2 claim again (rows 5 and 13: silence).
  std::optional<BidMessage> in0 = r1, in1 = r0;
  int last_send = 2;
  for (int step = 3; step <= 10; ++step) {
    if (in0) {
      ASSERT_TRUE(a0.receive(*in0, step).ok());
    }
    if (in1) {
      ASSERT_TRUE(a1.receive(*in1, step).ok());
    }
    a0.compute(step);
    a1.compute(step);
    in1 = a0.outgoing(step);
    in0 = a1.outgoing(step);
    if (in0 || in1) last_send = step;
  }
  EXPECT_EQ(last_send, 3);
  EXPECT_EQ(a0.beliefs()[0].winner, 1);
  EXPECT_EQ(a0.beliefs()[0].time, 2u);
  EXPECT_EQ(a1.beliefs()[0].time, 2u);
}

TEST(AllocationAgent, RefusesMessagesThatDoNotFitWithoutApplyingAnything) {
  const Scenario s = duel();
  AllocationAgent a(s, 0, {});
  BidMessage cbba;
  cbba.protocol = Protocol::kCbba;
  cbba.sender = 1;
  cbba.entries = {{0, 1, 5.0f, 0}};
  cbba.timestamps = {0, 1};
  EXPECT_FALSE(a.receive(cbba, 1).ok());
  BidMessage bad;
  bad.sender = 1;
  bad.entries = {{0, 1, 5.0f, 1}, {3, 1, 5.0f, 1}};
  EXPECT_FALSE(a.receive(bad, 1).ok());
  EXPECT_EQ(a.beliefs()[0].winner, kNoAgent);  // the valid first entry was not applied either
}

// A decoded message merges as receive() merges it; the other protocol is still refused, and a
// message from the agent itself still ignored.
TEST(AllocationAgent, ADecodedMessageMergesAsReceiveMergesIt) {
  const Scenario s = duel();
  AllocationAgent a0(s, 0, {}), by_receive(s, 1, {}), by_decoded(s, 1, {});
  a0.compute(1);
  by_receive.compute(1);
  by_decoded.compute(1);
  const auto m0 = a0.outgoing(1);
  ASSERT_TRUE(m0);
  const auto decoded = decode(encode(*m0), {s.num_agents(), s.num_tasks()});
  ASSERT_TRUE(decoded.ok());
  ASSERT_TRUE(by_receive.receive(*decoded, 2).ok());
  ASSERT_TRUE(by_decoded.receive_decoded(*decoded, 2).ok());
  EXPECT_EQ(by_decoded.beliefs()[0].winner, by_receive.beliefs()[0].winner);
  EXPECT_EQ(by_decoded.beliefs()[0].bid, by_receive.beliefs()[0].bid);
  EXPECT_EQ(by_decoded.beliefs()[0].time, by_receive.beliefs()[0].time);
  EXPECT_EQ(by_decoded.outgoing(2)->entries.size(), by_receive.outgoing(2)->entries.size());
  BidMessage cbba = *decoded;
  cbba.protocol = Protocol::kCbba;
  cbba.timestamps = {0, 1};
  EXPECT_FALSE(by_decoded.receive_decoded(cbba, 3).ok());
  BidMessage own = *decoded;
  own.sender = 1;
  own.entries[0].winner = 0;
  own.entries[0].time = 3;
  const TaskBelief before = by_decoded.beliefs()[0];
  ASSERT_TRUE(by_decoded.receive_decoded(own, 3).ok());
  EXPECT_EQ(by_decoded.beliefs()[0].time, before.time);
}

TEST(AllocationAgent, CbbaAlwaysSendsItsFullState) {
  const Scenario s = duel();
  AllocationOptions o;
  o.protocol = Protocol::kCbba;
  AllocationAgent a(s, 0, o);
  auto m = a.outgoing(1);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->entries.size(), 1u);
  EXPECT_EQ(m->timestamps.size(), 2u);
  EXPECT_TRUE(a.wants_to_send(2));
}

}  // namespace
}  // namespace tacc::agent
