#include "agent/node/agent_node.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace tacc::agent
