#include "agent/gate/observation.hpp"

#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <limits>
#include <map>
#include <memory>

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
    // Every feature set, in turn over the seeds.
    const FeatureSet set = static_cast<FeatureSet>(1 + seed % 3);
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
                               rng.bernoulli(0.5), rng.uniform()};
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

TEST(Observation, FeatureSetThreeReplacesStalenessByTheReceptionShare) {
  const Scenario s = line(5, 4);
  AllocationAgent me(s, 0, {});
  ObservationTracker v2(5, 4, 0, 100, 20, FeatureSet::kV2);
  ObservationTracker v3(5, 4, 0, 100, 20, FeatureSet::kV3);
  for (ObservationTracker* tr : {&v2, &v3}) {
    tr->on_message(msg(1, {{1, 1, 0.5f, 3}, {2, 2, 0.4f, 3}}), 5);
    tr->on_message(msg(3, {{3, 3, 0.3f, 4}}), 6);
  }
  ChannelFeedback fb{2, 4, 0.25, true, 0.375};
  const SendState send{true, 4, 10, 5, 20};
  const Observation b = v2.observe(me, {}, 10, fb, send);
  const Observation c = v3.observe(me, {}, 10, fb, send);
  EXPECT_EQ(c, v3.observe_reference(me, {}, 10, fb, send));
  EXPECT_DOUBLE_EQ(feature(b, Feature::kStaleness), 10.0 / 50.0);  // never sent: from frame 0
  EXPECT_DOUBLE_EQ(feature(c, Feature::kReceptionShare), 0.375);
  for (int i = 0; i < kObservationSize; ++i) {
    if (i == feature_index(Feature::kReceptionShare)) continue;
    EXPECT_EQ(b(i), c(i)) << i;
  }
  // A share out of range (a faulty channel) is clamped; the default is "nothing lost yet".
  fb.reception_share = 7.0;
  EXPECT_DOUBLE_EQ(feature(v3.observe(me, {}, 10, fb, send), Feature::kReceptionShare), 1.0);
  EXPECT_DOUBLE_EQ(ChannelFeedback{}.reception_share, 1.0);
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

// The verdict table equals the rules' decision on every combination of relation, bid order and
// time order, ties, -0, NaN and nobody included.
TEST(Observation, WouldChangeIsTheAcbbaRulesVerdict) {
  const int winners[] = {kNoAgent, 0, 1, 2, 3};
  const Bid bids[] = {0.0f, -0.0f, 0.25f, 0.5f, std::numeric_limits<float>::quiet_NaN()};
  const Tick times[] = {0, 1, 2, 7};
  int checked = 0, changes = 0;
  for (auto [sender, receiver] : {std::pair{0, 1}, std::pair{1, 0}, std::pair{2, 3}})
    for (int zs : winners)
      for (int zr : winners)
        for (Bid ys : bids)
          for (Bid yr : bids)
            for (Tick ts : times)
              for (Tick tr : times) {
                const TaskBelief sent{zs, ys, ts}, held{zr, yr, tr};
                const bool expected =
                    decide_acbba({sender, receiver, sent, held}, AcbbaRules::kTotalOrder).action !=
                    Action::kLeave;
                ASSERT_EQ(acbba_would_change(sender, receiver, sent, held), expected)
                    << sender << "->" << receiver << " sent " << zs << "/" << ys << "/" << ts
                    << " held " << zr << "/" << yr << "/" << tr;
                ++checked;
                changes += expected;
              }
  EXPECT_GT(changes, checked / 10);
  EXPECT_LT(changes, checked);
}

// The neighbour features straight from their definitions, with state of its own (what each
// sender last said, when, whose claims it carried): an independent check of the tracker's
// message handling, with or without shared digests.
class ReferenceNeighbourhood {
 public:
  ReferenceNeighbourhood(int n, int self, int window) : n_(n), self_(self), window_(window) {}
  void on_message(const BidMessage& m, int frame, int num_tasks) {
    if (m.sender < 0 || m.sender >= n_ || m.sender == self_) return;
    heard_[m.sender] = frame;
    for (const BidEntry& e : m.entries) {
      if (e.task < 0 || e.task >= num_tasks) continue;
      known_[{m.sender, e.task}] = {e.winner, e.bid, e.time};
      if (e.winner >= 0 && e.winner < n_ && e.winner != m.sender)
        relayed_[{m.sender, e.winner}] = frame;
    }
  }
  // Features 0 (over n), 1 and 2.
  std::array<double, 3> features(const AllocationAgent& agent, std::span<const BidEntry> outgoing,
                                 int frame) const {
    auto recent = [&](int at) { return at > 0 && frame - at <= window_; };
    std::vector<int> heard;
    for (const auto& [k, at] : heard_)
      if (recent(at)) heard.push_back(k);
    auto relays = [&](int a, int b) {
      auto it = relayed_.find({a, b});
      return it != relayed_.end() && recent(it->second);
    };
    // Largest clique of the heard (plus the agent): every subset tried.
    const int h = static_cast<int>(heard.size());
    int best = 0;
    for (uint32_t set = 0; set < (1u << h); ++set) {
      bool clique = true;
      for (int a = 0; a < h && clique; ++a)
        for (int b = a + 1; b < h && clique; ++b)
          if (set >> a & set >> b & 1)
            clique = relays(heard[a], heard[b]) || relays(heard[b], heard[a]);
      if (clique) best = std::max(best, std::popcount(set));
    }
    int disagree = 0, pairs = 0, changes = 0;
    for (int k : heard) {
      bool differs = false;
      for (const auto& [key, b] : known_)
        if (key.first == k && b.time > 0 && b.winner != agent.beliefs()[key.second].winner)
          differs = true;
      disagree += differs;
    }
    for (const BidEntry& e : outgoing)
      for (int k : heard) {
        auto it = known_.find({k, e.task});
        const TaskBelief theirs = it == known_.end() ? TaskBelief{} : it->second;
        ++pairs;
        changes += decide_acbba({self_, k, {e.winner, e.bid, e.time}, theirs},
                                AcbbaRules::kTotalOrder)
                       .action != Action::kLeave;
      }
    return {static_cast<double>(1 + best) / n_, h ? static_cast<double>(disagree) / h : 0.0,
            pairs ? static_cast<double>(changes) / pairs : 0.0};
  }

 private:
  int n_, self_, window_;
  std::map<int, int> heard_;
  std::map<std::pair<int, int>, TaskBelief> known_;
  std::map<std::pair<int, int>, int> relayed_;
};

// Several receivers of one swarm hear each broadcast through one shared digest (as the frame
// engine's receivers share one WireMessage), each with its own losses; a twin of each tracker
// gets the same messages without digests. Every decision's observation is the twin's and the
// reference's, and observe_reference's, whatever the losses, repeats, tasks out of range or
// twice in a message. Seeds fixed; equality exact.
TEST(Observation, SharedDigestsChangeNoObservation) {
  int digest_uses = 0, second_slot_uses = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    Rng rng(100 + seed);
    const int n = 5 + static_cast<int>(rng.below(6)), m = 3 + static_cast<int>(rng.below(70));
    const Scenario s = line(n, m);
    std::vector<AllocationAgent> agents;
    for (int a = 0; a < n; ++a) agents.emplace_back(s, a, AllocationOptions{});
    const FeatureSet set = seed % 2 ? FeatureSet::kV1 : FeatureSet::kV2;
    const int window = 6;
    std::vector<ObservationTracker> with, without;
    std::vector<ReferenceNeighbourhood> reference;
    for (int r = 0; r < n; ++r) {
      with.emplace_back(n, m, r, 300, window, set);
      without.emplace_back(n, m, r, 300, window, set);
      reference.emplace_back(n, r, window);
    }
    std::vector<int> last_used(n, 0);
    int frame = 1;
    for (int step = 0; step < 150; ++step) {
      frame += 1 + static_cast<int>(rng.below(rng.bernoulli(0.1) ? 12 : 3));
      for (int a = 0; a < n; ++a) {
        agents[a].compute(frame);
        if (!rng.bernoulli(0.5)) continue;
        const auto clean = agents[a].outgoing(frame, rng.bernoulli(0.3));
        if (!clean) continue;
        auto out = std::make_unique<BidMessage>(*clean);
        if (rng.bernoulli(0.05) && !out->entries.empty())
          out->entries.push_back(out->entries.front());  // a task twice
        if (rng.bernoulli(0.05)) out->entries.push_back({m + 3, a, 0.5f, 1});  // out of range
        auto digest = std::make_shared<MessageDigest>();
        for (int r = 0; r < n; ++r) {
          if (r == a || !rng.bernoulli(0.75)) continue;
          const int times = rng.bernoulli(0.05) ? 2 : 1;  // delivered twice
          for (int t = 0; t < times; ++t) {
            ASSERT_TRUE(agents[r].receive(*clean, frame).ok());
            with[r].on_message(*out, frame, digest.get());
            without[r].on_message(*out, frame);
            reference[r].on_message(*out, frame, m);
          }
        }
        digest_uses += digest->relative[0].against != 0;
        second_slot_uses += digest->relative[1].against != 0;
      }
      for (int r = 0; r < n; ++r) {
        if (!rng.bernoulli(0.6)) continue;
        std::vector<BidEntry> pending;
        agents[r].pending_entries(frame, &pending);
        const ChannelFeedback fb{static_cast<int>(rng.below(5)), 4, rng.uniform(), true};
        const SendState send{rng.bernoulli(0.5), static_cast<int>(rng.below(20)), 10, 3, 20};
        const Observation a = with[r].observe(agents[r], pending, frame, fb, send);
        const Observation b = without[r].observe(agents[r], pending, frame, fb, send);
        ASSERT_EQ(a, b) << "seed " << seed << " step " << step << " receiver " << r;
        ASSERT_EQ(a, with[r].observe_reference(agents[r], pending, frame, fb, send));
        const auto ref = reference[r].features(agents[r], pending, frame);
        if (set == FeatureSet::kV1) {
          ASSERT_EQ(a(0), ref[0]) << "seed " << seed << " step " << step;
        }
        ASSERT_EQ(a(1), ref[1]) << "seed " << seed << " step " << step;
        ASSERT_EQ(a(2), ref[2]) << "seed " << seed << " step " << step;
        if (rng.bernoulli(0.3)) {
          with[r].on_sent(agents[r], frame);
          without[r].on_sent(agents[r], frame);
        }
      }
    }
  }
  // Digests were filled (`against` set), not left empty, in both slots.
  EXPECT_GT(digest_uses, 100);
  EXPECT_GT(second_slot_uses, 10);
}

}  // namespace
}  // namespace tacc::agent
