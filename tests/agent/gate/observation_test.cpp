#include "agent/gate/observation.hpp"

#include <gtest/gtest.h>

#include "agent/common/random.hpp"

namespace tacc::agent {
namespace {

Scenario line(int n, int m) {
  Scenario s;
  s.side_m = 100000;
  s.discount = 0.99;
  for (int a = 0; a < n; ++a) s.agents.push_back({a, {1000.0 * a, 0}, 10.0, 2});
  for (int k = 0; k < m; ++k) {
    TaskSpec t;
    t.id = k;
    t.position = {500.0 + 1000.0 * k, 100};
    s.tasks.push_back(t);
  }
  return s;
}

BidMessage msg(int sender, std::vector<BidEntry> entries) {
  BidMessage m;
  m.sender = sender;
  m.entries = std::move(entries);
  return m;
}

TEST(Observation, CliqueFeaturesFollowTheKnownNeighbourGraph) {
  const Scenario s = line(5, 4);
  AllocationAgent me(s, 0, {});
  ObservationTracker tr(5, 4, 0, 100);
  // Agents 1, 2, 3 are heard; 1 relays 2's claim and 2 relays 1's: {0, 1, 2} is a clique.
  // 3 relays nobody: {0, 3} is another. Agent 4 is never heard.
  tr.on_message(msg(1, {{1, 1, 0.5f, 3}, {2, 2, 0.4f, 3}}), 5);
  tr.on_message(msg(2, {{2, 2, 0.4f, 3}, {1, 1, 0.5f, 3}}), 5);
  tr.on_message(msg(3, {{3, 3, 0.3f, 4}}), 6);
  ChannelFeedback fb{2, 4, 0.25, true};
  const Observation o = tr.observe(me, {}, 10, fb, {});
  EXPECT_EQ(o, tr.observe_reference(me, {}, 10, fb, {}));
  EXPECT_DOUBLE_EQ(o(0), 3.0 / 5.0);
  // Agent 0 believes nobody wins anything; 1, 2 and 3 claim tasks: all three heard neighbours
  // disagree.
  EXPECT_DOUBLE_EQ(o(1), 1.0);
  EXPECT_DOUBLE_EQ(o(2), 0.0);  // nothing to send
  EXPECT_DOUBLE_EQ(o(3), 0.2);  // never sent: 10 frames / 50
  EXPECT_DOUBLE_EQ(o(4), 0.1);
  EXPECT_DOUBLE_EQ(o(5), 0.5);
  EXPECT_DOUBLE_EQ(o(6), 0.25);
  EXPECT_DOUBLE_EQ(o(7), 1.0);
  // 30 frames later nobody is recent any more: the agent is alone.
  const Observation late = tr.observe(me, {}, 40, {}, {});
  EXPECT_DOUBLE_EQ(late(0), 1.0 / 5.0);
  EXPECT_DOUBLE_EQ(late(1), 0.0);
  // 1 and 3 speak again, and now 1 relays 3's claim: the expired edges stay gone, 1-3 is new.
  tr.on_message(msg(1, {{1, 1, 0.5f, 3}, {3, 3, 0.3f, 4}}), 41);
  tr.on_message(msg(3, {{3, 3, 0.3f, 4}}), 41);
  const Observation again = tr.observe(me, {}, 42, {}, {});
  EXPECT_EQ(again, tr.observe_reference(me, {}, 42, {}, {}));
  EXPECT_DOUBLE_EQ(again(0), 3.0 / 5.0);  // {0, 1, 3}
  EXPECT_DOUBLE_EQ(again(1), 1.0);
}

TEST(Observation, SendFeaturesFollowTheEventGatesSignals) {
  const Scenario s = line(3, 4);
  AllocationAgent me(s, 0, {});
  ObservationTracker tr(3, 4, 0, 100);
  const Observation before = tr.observe(me, {}, 1, {}, {false, 3, 10});
  EXPECT_DOUBLE_EQ(before(8), 0.0);
  EXPECT_DOUBLE_EQ(before(9), 0.3);
  EXPECT_DOUBLE_EQ(before(10), 0.0);
  me.compute(1);  // claims its two nearest tasks
  const auto pending = me.pending_entries(1);
  ASSERT_EQ(pending.size(), 2u);
  const Observation o = tr.observe(me, pending, 1, {}, {true, 12, 10});
  EXPECT_DOUBLE_EQ(o(8), 1.0);
  EXPECT_DOUBLE_EQ(o(9), 1.0);         // refresh due: capped
  EXPECT_DOUBLE_EQ(o(10), 2.0 / 4.0);  // two claims it has not sent yet
  EXPECT_DOUBLE_EQ(o(11), 2.0 / 4.0);
  tr.on_sent(me, 1);
  EXPECT_DOUBLE_EQ(tr.observe(me, {}, 2, {}, {})(10), 0.0);
  EXPECT_DOUBLE_EQ(tr.observe(me, {}, 2, {}, {false, 5, 0})(9), 0.0);  // no refresh at all
}

// The incremental features equal the definitions computed from scratch, decision after decision,
// in a random swarm where agents claim, relay, go silent (frames jump past the recency window)
// and the agent sends now and then. Seeds fixed; equality is exact (the same integer ratios).
TEST(Observation, IncrementalFeaturesEqualTheReferenceDefinitions) {
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    Rng rng(seed);
    const int n = 6 + static_cast<int>(rng.below(10)), m = 4 + static_cast<int>(rng.below(12));
    const Scenario s = line(n, m);
    std::vector<AllocationAgent> agents;
    for (int a = 0; a < n; ++a) agents.emplace_back(s, a, AllocationOptions{});
    // Both feature sets, alternating over the seeds.
    const FeatureSet set = seed % 2 ? FeatureSet::kV1 : FeatureSet::kV2;
    ObservationTracker tr(n, m, 0, 300, 8, set);
    int frame = 1;
    for (int step = 0; step < 120; ++step) {
      frame += 1 + static_cast<int>(rng.below(rng.bernoulli(0.1) ? 15 : 3));
      for (int a = 0; a < n; ++a) agents[a].compute(frame);
      for (int a = 1; a < n; ++a) {
        if (!rng.bernoulli(0.4)) continue;
        const auto out = agents[a].outgoing(frame, rng.bernoulli(0.2));
        if (!out) continue;
        for (int b = 0; b < n; ++b)
          if (b != a && rng.bernoulli(0.7)) {
            ASSERT_TRUE(agents[b].receive(*out, frame).ok());
          }
        tr.on_message(*out, frame);
      }
      agents[0].compute(frame);
      std::vector<BidEntry> pending;
      agents[0].pending_entries(frame, &pending);
      const ChannelFeedback fb{static_cast<int>(rng.below(5)), 4, rng.uniform(),
                               rng.bernoulli(0.5)};
      const SendState send{rng.bernoulli(0.5), static_cast<int>(rng.below(20)), 10,
                           static_cast<int>(rng.below(25)), 20};
      const Observation fast = tr.observe(agents[0], pending, frame, fb, send);
      ASSERT_EQ(fast, tr.observe_reference(agents[0], pending, frame, fb, send))
          << "seed " << seed << " step " << step << "\n"
          << fast.transpose() << "\n"
          << tr.observe_reference(agents[0], pending, frame, fb, send).transpose();
      if (rng.bernoulli(0.3)) {
        if (const auto out = agents[0].outgoing(frame)) {
          for (int b = 1; b < n; ++b)
            if (rng.bernoulli(0.7)) {
              ASSERT_TRUE(agents[b].receive(*out, frame).ok());
            }
          tr.on_sent(agents[0], frame);
        }
      }
    }
  }
}

TEST(Observation, FeatureSetTwoReplacesTheSizeAndLengthDependentFeatures) {
  const Scenario s = line(5, 4);
  AllocationAgent me(s, 0, {});
  ObservationTracker v1(5, 4, 0, 100, 20, FeatureSet::kV1);
  ObservationTracker v2(5, 4, 0, 100, 20, FeatureSet::kV2);
  EXPECT_EQ(v2.feature_set(), FeatureSet::kV2);
  for (ObservationTracker* tr : {&v1, &v2}) {
    tr->on_message(msg(1, {{1, 1, 0.5f, 3}, {2, 2, 0.4f, 3}}), 5);
    tr->on_message(msg(2, {{2, 2, 0.4f, 3}, {1, 1, 0.5f, 3}}), 5);
    tr->on_message(msg(3, {{3, 3, 0.3f, 4}}), 6);
  }
  const ChannelFeedback fb{2, 4, 0.25, true};
  const SendState send{true, 4, 10, 5, 20};
  const Observation a = v1.observe(me, {}, 10, fb, send);
  const Observation b = v2.observe(me, {}, 10, fb, send);
  EXPECT_EQ(b, v2.observe_reference(me, {}, 10, fb, send));
  // The clique {0, 1, 2} over n = 5 (kV1) and over the 4 heard-or-self vertices (kV2).
  EXPECT_DOUBLE_EQ(feature(a, Feature::kBkCliqueShare), 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(feature(b, Feature::kCliqueHeardShare), 3.0 / 4.0);
  // Time 10 / 100 (kV1); 5 of the floor's 20 rounds held back (kV2).
  EXPECT_DOUBLE_EQ(feature(a, Feature::kTime), 0.1);
  EXPECT_DOUBLE_EQ(feature(b, Feature::kFloorProgress), 0.25);
  // Nothing changed since the last send (kV1); last heard at frame 6: 4 frames / 50 (kV2).
  EXPECT_DOUBLE_EQ(feature(a, Feature::kChangedEntriesShare), 0.0);
  EXPECT_DOUBLE_EQ(feature(b, Feature::kSilence), 4.0 / 50.0);
  // The other positions are the same in both sets.
  for (int i : {1, 2, 3, 5, 6, 7, 8, 9, 11}) EXPECT_EQ(a(i), b(i)) << i;
  // The floor off: no progress; never heard: silence counts from the start and saturates.
  ObservationTracker alone(5, 4, 0, 100, 20, FeatureSet::kV2);
  const Observation c = alone.observe(me, {}, 80, {}, {true, 30, 10, 30, 0});
  EXPECT_DOUBLE_EQ(feature(c, Feature::kFloorProgress), 0.0);
  EXPECT_DOUBLE_EQ(feature(c, Feature::kSilence), 1.0);
  EXPECT_DOUBLE_EQ(feature(c, Feature::kCliqueHeardShare), 1.0);
}

TEST(Observation, ValueOfMessageCountsWhatTheRulesWouldChange) {
  const Scenario s = line(3, 3);
  AllocationAgent me(s, 0, {});
  me.compute(1);  // bids on its two nearest tasks, 0 and 1
  ObservationTracker tr(3, 3, 0, 100);
  // Neighbour 1 already knows agent 0's claim on task 0 (same stamp); neighbour 2 knows nothing.
  const auto& b0 = me.beliefs()[0];
  tr.on_message(msg(1, {{0, 0, b0.bid, b0.time}}), 1);
  tr.on_message(msg(2, {{2, 2, 0.1f, 1}}), 1);
  const auto pending = me.pending_entries(1);
  ASSERT_EQ(pending.size(), 2u);  // tasks 0 and 1
  const Observation o = tr.observe(me, pending, 2, {}, {});
  EXPECT_EQ(o, tr.observe_reference(me, pending, 2, {}, {}));
  // Pairs: (1, task 0) known -> leave; (1, task 1) new -> update; (2, task 0), (2, task 1) ->
  // update.
  EXPECT_DOUBLE_EQ(o(2), 3.0 / 4.0);
  tr.on_sent(me, 2);
  EXPECT_DOUBLE_EQ(tr.observe(me, pending, 7, {}, {})(3), 0.1);
}

}  // namespace
}  // namespace tacc::agent
