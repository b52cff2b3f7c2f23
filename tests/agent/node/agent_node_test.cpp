#include "agent/node/agent_node.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace tacc::agent {
namespace {

Scenario two() {
  Scenario s;
  s.side_m = 10000;
  s.discount = 0.99;
  s.nodes.compute_frames_min = 2;
  s.nodes.compute_frames_max = 4;
  s.agents.push_back({0, {0, 0}, 10.0, 1});
  s.agents.push_back({1, {1500, 0}, 10.0, 1});
  TaskSpec t;
  t.position = {1000, 0};
  s.tasks.push_back(t);
  return s;
}

AgentNodeOptions opts(const Scenario& s, GateOptions gate = {}) {
  AgentNodeOptions o;
  o.allocation = allocation_options_for(s);
  o.gate = gate;
  return o;
}

TEST(AgentNode, RoundsTakeTheirSeededComputeTimeAndAnswerBusyMeanwhile) {
  const Scenario s = two();
  AgentNode a(s, 0, 7, opts(s)), b(s, 0, 7, opts(s));
  std::vector<int> decided;
  for (int f = 1; f <= 40; ++f) {
    const auto x = a.step(f, {});
    const auto y = b.step(f, {});
    EXPECT_EQ(x.status, y.status);  // same seed, same schedule
    if (x.status == NodeStatus::kDecided) decided.push_back(f);
  }
  ASSERT_GE(decided.size(), 10u);
  for (size_t i = 1; i < decided.size(); ++i) {
    EXPECT_GE(decided[i] - decided[i - 1], 2);
    EXPECT_LE(decided[i] - decided[i - 1], 4);
  }
  AgentNode other(s, 0, 8, opts(s));
  std::vector<int> other_decided;
  for (int f = 1; f <= 40; ++f)
    if (other.step(f, {}).status == NodeStatus::kDecided) other_decided.push_back(f);
  EXPECT_NE(decided, other_decided);
}

TEST(AgentNode, RefusesDeliveriesThatAreNotFromTheirSource) {
  const Scenario s = two();
  AgentNode a(s, 0, 1, opts(s));
  AgentNode b(s, 1, 1, opts(s));
  std::vector<uint8_t> from_b;
  for (int f = 1; f <= 4 && from_b.empty(); ++f) from_b = b.step(f, {}).message;
  ASSERT_FALSE(from_b.empty());
  auto bytes = [](std::vector<uint8_t> v) { return make_wire_message(std::move(v)); };
  // The first claims the wrong source, the second is garbage.
  const auto out = a.step(1, {{0, 0, bytes(from_b)}, {1, 3, bytes({1, 2, 3})}});
  EXPECT_EQ(out.rejected_messages, 2);
}

TEST(AgentNode, RecordsGateDecisionsWithObservationsAndCosts) {
  const Scenario s = two();
  GateOptions g;
  g.kind = GateKind::kPolicy;
  g.policy = std::make_shared<const GatePolicy>(GatePolicy::initial({kObservationSize, 8, 1}, 1));
  g.record = true;
  AgentNode a(s, 0, 3, opts(s, g));
  for (int f = 1; f <= 30; ++f) a.step(f, {}, {1, 4, 0.5, true});
  ASSERT_FALSE(a.decisions().empty());
  const GateDecision& d = a.decisions().front();
  EXPECT_LT(d.log_prob, 0.0);
  EXPECT_EQ(d.observation(5), 0.25);  // queue 1 of 4
  EXPECT_EQ(d.observation(6), 0.5);
  EXPECT_EQ(d.observation(7), 1.0);
  EXPECT_EQ(d.observation(8), 1.0);   // its first claims: changed since its (no) last send
  EXPECT_GT(d.observation(11), 0.0);  // and something to send
  for (const auto& x : a.decisions()) EXPECT_EQ(x.action, x.bytes > 0);
}

// Two nodes on an ideal channel (what one transmits at f reaches the other at f + 1), stepped
// frame by frame; each node's lookahead, taken whenever the channel would have asked it, must
// predict every uplink until its next act frame, or until a delivery cuts it short.
void expect_lookahead_exact(const GateOptions& gate, int frames) {
  Scenario s = two();
  s.nodes.refresh_rounds = 4;
  std::vector<AgentNode> nodes;
  for (int i = 0; i < 2; ++i) nodes.emplace_back(s, i, 11, opts(s, gate));
  std::vector<Lookahead> claim(2, Lookahead{1, {}});
  std::vector<NodeFrameOutput> last(2);
  std::vector<std::vector<ReceivedMessage>> inbox(2);
  int predicted = 0, idle_ends = 0;
  for (int f = 1; f <= frames; ++f) {
    std::vector<std::vector<ReceivedMessage>> next(2);
    for (int i = 0; i < 2; ++i) {
      Lookahead& c = claim[i];
      const bool delivered = !inbox[i].empty();
      const bool idle_end = std::find(c.idle_round_ends.begin(), c.idle_round_ends.end(), f) !=
                            c.idle_round_ends.end();
      const bool asked = f >= c.next_act_frame || (idle_end && delivered);
      const NodeFrameOutput out = nodes[i].step(f, inbox[i]);
      if (!asked) {
        ++predicted;
        idle_ends += idle_end;
        EXPECT_EQ(out.status, idle_end ? NodeStatus::kDecided : NodeStatus::kBusy) << f;
        EXPECT_FALSE(out.transmit) << f;
        EXPECT_EQ(out.rejected_messages, 0) << f;
        EXPECT_EQ(out.bundle, last[i].bundle) << f;
        EXPECT_EQ(out.path, last[i].path) << f;
        if (delivered) {  // the next round end acts
          int end = c.next_act_frame;
          for (int r : c.idle_round_ends)
            if (r > f) {
              end = r;
              break;
            }
          c = Lookahead{end, {}};
        }
      } else {
        c = nodes[i].lookahead(f, frames, 64);
        ASSERT_GT(c.next_act_frame, f);
        ASSERT_LE(c.next_act_frame, std::max(frames, f + 1));
        last[i] = out;
      }
      if (out.transmit) next[1 - i].push_back({i, 0, make_wire_message(out.message)});
    }
    inbox = std::move(next);
  }
  // Not vacuous: most frames were predicted, idle round ends among them.
  EXPECT_GT(predicted, frames / 2);
  EXPECT_GT(idle_ends, 0);
}

TEST(AgentNode, LookaheadPredictsEveryUplinkUntilTheNodeCanAct) {
  expect_lookahead_exact(GateOptions{}, 300);
  GateOptions random;
  random.kind = GateKind::kRandom;
  random.probability = 0.5;
  expect_lookahead_exact(random, 300);
}

TEST(AgentNode, LookaheadStaysInsideTheEpisodeAndItsRoundEndBound) {
  const Scenario s = two();
  AgentNode a(s, 0, 7, opts(s));
  for (int f = 1; f <= 200; ++f) {
    a.step(f, {});
    const Lookahead la = a.lookahead(f, 120, 3);
    EXPECT_GT(la.next_act_frame, f);
    EXPECT_LE(la.next_act_frame, std::max(120, f + 1));
    EXPECT_LE(la.idle_round_ends.size(), 3u);
    for (size_t i = 0; i < la.idle_round_ends.size(); ++i) {
      EXPECT_GT(la.idle_round_ends[i], i ? la.idle_round_ends[i - 1] : f);
      EXPECT_LT(la.idle_round_ends[i], la.next_act_frame);
    }
  }
}

}  // namespace
}  // namespace tacc::agent
