#include "agent/gate/gate.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "tests/agent/fixtures.hpp"

namespace tacc::agent {
namespace {

namespace fs = std::filesystem;

const std::string kPolicyFile = std::string(TACC_SOURCE_DIR) + "/launch/policies/swarm_30uav.pb";

TEST(Gate, SpecsParseAndBadOnesAreRefused) {
  EXPECT_EQ(parse_gate("always")->kind, GateKind::kAlways);
  EXPECT_EQ(parse_gate("event")->kind, GateKind::kEvent);
  EXPECT_EQ(parse_gate("news")->kind, GateKind::kNews);
  auto r = parse_gate("random:0.25");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->kind, GateKind::kRandom);
  EXPECT_EQ(r->probability, 0.25);
  EXPECT_FALSE(parse_gate("random:1.5").ok());
  EXPECT_FALSE(parse_gate("random:").ok());
  EXPECT_FALSE(parse_gate("sometimes").ok());
  auto missing = parse_gate("policy:/nonexistent.pb");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("cannot open policy file"), std::string::npos);
}

TEST(Gate, EverySpellingParsesToItsKind) {
  EXPECT_EQ(parse_gate("full")->kind, GateKind::kFull);
  EXPECT_EQ(parse_gate("random:0")->probability, 0.0);
  EXPECT_EQ(parse_gate("random:1")->probability, 1.0);
  auto topic = parse_gate("policy:topic");
  ASSERT_TRUE(topic.ok());
  EXPECT_EQ(topic->kind, GateKind::kPolicy);
  EXPECT_EQ(topic->policy, nullptr);  // the weights come later
  auto file = parse_gate("policy:" + kPolicyFile);
  ASSERT_TRUE(file.ok()) << file.error().message;
  EXPECT_EQ(file->kind, GateKind::kPolicy);
  ASSERT_NE(file->policy, nullptr);
  EXPECT_FALSE(file->greedy);
  EXPECT_FALSE(file->record);
}

// Each way a spec can be wrong, with the category that decides the exit code and the message.
TEST(Gate, ParseErrorsCarryTheirCodeAndSayWhatWasWrong) {
  struct Case {
    std::string spec;
    Code code;
    std::string message;  // a part of it
  };
  const std::string kinds = "--gate: must be always, full, event, news, random:P or policy:FILE, got '";
  const std::vector<Case> cases = {
      {"random:1.5", Code::kInvalidArgument,
       "--gate: random:P needs 0 <= P <= 1, got 'random:1.5'"},
      {"random:-0.1", Code::kInvalidArgument, "random:P needs 0 <= P <= 1"},
      {"random:", Code::kInvalidArgument, "random:P needs 0 <= P <= 1, got 'random:'"},
      {"random:0.5x", Code::kInvalidArgument, "random:P needs 0 <= P <= 1"},
      {"random:nan", Code::kInvalidArgument, "random:P needs 0 <= P <= 1"},
      {"sometimes", Code::kInvalidArgument, kinds + "sometimes'"},
      {"", Code::kInvalidArgument, kinds + "'"},
      {"Always", Code::kInvalidArgument, kinds + "Always'"},
      {"policy", Code::kInvalidArgument, kinds + "policy'"},
      {"policy:/nonexistent.pb", Code::kNotFound,
       "--gate: /nonexistent.pb: cannot open policy file"},
      {"policy:", Code::kNotFound, "--gate: : cannot open policy file"},
  };
  for (const Case& c : cases) {
    auto r = parse_gate(c.spec);
    ASSERT_FALSE(r.ok()) << c.spec;
    EXPECT_EQ(r.error().code, c.code) << c.spec << ": " << r.error().message;
    EXPECT_NE(r.error().message.find(c.message), std::string::npos) << r.error().message;
    EXPECT_EQ(exit_code(r.error()), 2) << c.spec;  // bad input, whatever the kind
  }
}

TEST(Gate, ADamagedPolicyFileIsCorruption) {
  const fs::path dir = fs::temp_directory_path() / ("tacc_gate_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path garbage = dir / "garbage.pb", edited = dir / "edited.pb";
  std::ofstream(garbage, std::ios::binary) << "not a policy";
  idl::Policy p = GatePolicy::initial({kObservationSize, 4, 1}, 1).to_proto(1);
  p.mutable_actor()->set_parameters(0, 0.5);  // the checksum no longer matches
  std::ofstream(edited, std::ios::binary) << p.SerializeAsString();

  auto r = parse_gate("policy:" + garbage.string());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Code::kCorruption);
  EXPECT_EQ(r.error().message.rfind("--gate: " + garbage.string() + ": policy refused", 0), 0u)
      << r.error().message;
  r = parse_gate("policy:" + edited.string());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Code::kCorruption);
  EXPECT_NE(r.error().message.find("checksum mismatch"), std::string::npos) << r.error().message;
  fs::remove_all(dir);
}

Scenario one_task() { return testing::two_agents_one_task(); }

TEST(Gate, EventGateSendsOnChangeOrWhenTheRefreshIsDue) {
  const Scenario s = one_task();
  AllocationAgent agent(s, 0, {});
  GateOptions o;
  o.kind = GateKind::kEvent;
  Gate g(o, s, 0, 1, /*refresh_rounds=*/2);
  agent.compute(1);  // its first bid: a change
  g.on_round_end();
  EXPECT_TRUE(g.decide(agent, 1, {}).action);
  g.on_sent(agent, 1);
  g.on_round_end();
  EXPECT_FALSE(g.decide(agent, 2, {}).action);  // nothing new, one round since the send
  g.on_round_end();
  EXPECT_TRUE(g.decide(agent, 3, {}).action);  // the refresh is due
}

// The news gate: the event gate's rule without the refresh. It sends a change, holds a due
// refresh, which the safety floor then sends after K rounds held, and sends the next change at
// once. As in a node, the gate is asked only when the protocol has something to send: here the
// refresh, due from 2 rounds after the last send.
TEST(Gate, NewsGateSendsOnChangeAndLeavesTheRefreshToTheFloor) {
  Scenario s = one_task();
  s.nodes.floor_rounds = 3;
  AllocationAgent agent(s, 0, {});
  auto parsed = parse_gate("news");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  EXPECT_EQ(parsed->kind, GateKind::kNews);
  Gate g(*parsed, s, 0, 1, /*refresh_rounds=*/2);
  agent.compute(1);  // its first bid: a change
  g.on_round_end();
  const GateDecision first = g.decide(agent, 1, {});
  EXPECT_TRUE(first.action);
  EXPECT_FALSE(first.forced);
  g.on_sent(agent, 1);
  // Nothing new from here: the event gate would refresh at round 3; the news gate holds rounds
  // 3-5 (round 2 has nothing due, so it is not asked) and the floor sends at round 6.
  std::vector<int> sent_at;
  int since_send = 0;
  for (int f = 2; f <= 11; ++f) {
    g.on_round_end();
    if (++since_send < 2) continue;  // nothing due: the node does not ask
    const GateDecision d = g.decide(agent, f, {});
    EXPECT_FALSE(d.action) << "frame " << f;
    if (Gate::transmits(d)) {
      g.on_sent(agent, f);
      sent_at.push_back(f);
      since_send = 0;
    }
  }
  EXPECT_EQ(sent_at, (std::vector<int>{6, 11}));
  // A new bid is news again: sent at once, by the gate itself.
  BidMessage rival;
  rival.sender = 1;
  rival.entries.push_back({0, 1, 1e9f, 12});  // outbids agent 0 on task 0
  const uint64_t before = agent.revision();
  ASSERT_TRUE(agent.receive_decoded(rival, 12).ok());
  agent.compute(12);
  ASSERT_NE(agent.revision(), before);
  g.on_round_end();
  const GateDecision news = g.decide(agent, 12, {});
  EXPECT_TRUE(news.action);
  EXPECT_FALSE(news.forced);
}

// The news-fits rule of a policy file: news goes out without the network when the last frame left
// at least the slots its message needs; otherwise, and for anything but news, the network
// decides (here one that never transmits).
TEST(Gate, ThePolicysNewsFitsRuleSendsNewsTheLastFrameHadRoomFor) {
  Scenario s = one_task();
  s.channel.slots_per_frame = 10;
  s.channel.mtu_bits = 100;  // the one-entry message, 18 bytes = 144 bits, needs 2 slots
  GatePolicy silent = GatePolicy::initial({kObservationSize, 4, 1}, 1, kLatestFeatureSet);
  Eigen::VectorXd& w = silent.mutable_actor().mutable_parameters();
  w(w.size() - 1) = -50;  // P(transmit) about 0
  auto decide = [&](const GatePolicy& policy, double occupancy, bool news) {
    AllocationAgent agent(s, 0, {});
    GateOptions o;
    o.kind = GateKind::kPolicy;
    o.greedy = true;
    o.policy = std::make_shared<const GatePolicy>(policy);
    Gate g(o, s, 0, 1, /*refresh_rounds=*/2);
    agent.compute(1);  // its first bid: news
    if (!news) {
      g.on_sent(agent, 1);
      g.on_round_end();
      g.on_round_end();  // the refresh is due: something to send, but no news
    }
    ChannelFeedback fb;
    fb.slot_occupancy = static_cast<float>(occupancy);
    return g.decide(agent, 3, fb);
  };
  const GatePolicy rule = silent.with_news_fits(true);
  for (double occupancy : {0.0, 0.5, 0.8}) {  // 10, 5 and 2 free slots: room for 2
    const GateDecision d = decide(rule, occupancy, true);
    EXPECT_TRUE(d.action) << occupancy;
    EXPECT_TRUE(d.news_fits) << occupancy;
    EXPECT_EQ(d.log_prob, 0.0);
    EXPECT_FALSE(decide(silent, occupancy, true).action) << "without the rule";
  }
  for (double occupancy : {0.9, 1.0}) {  // 1 and 0 free slots: the network holds it
    const GateDecision d = decide(rule, occupancy, true);
    EXPECT_FALSE(d.action) << occupancy;
    EXPECT_FALSE(d.news_fits) << occupancy;
  }
  const GateDecision refresh = decide(rule, 0.0, false);  // no news: the network's choice
  EXPECT_FALSE(refresh.action);
  EXPECT_FALSE(refresh.news_fits);
}

// The safety floor: a gate that holds back what the protocol has to send for K rounds in a row
// is overruled at the next such round; the count starts again from the send.
TEST(Gate, TheSafetyFloorSendsWhatAGateHeldBackForKRoundsInARow) {
  Scenario s = one_task();
  s.nodes.floor_rounds = 3;
  AllocationAgent agent(s, 0, {});
  agent.compute(1);  // its first bid: something to send
  GateOptions never;
  never.kind = GateKind::kRandom;
  never.probability = 0.0;
  Gate g(never, s, 0, 1, 0);
  int f = 1;
  for (int cycle = 0; cycle < 2; ++cycle) {
    for (int held = 0; held < 3; ++held, ++f) {
      g.on_round_end();
      const GateDecision d = g.decide(agent, f, {});
      EXPECT_FALSE(d.action) << "frame " << f;
      EXPECT_FALSE(d.forced) << "frame " << f;
      EXPECT_FALSE(Gate::transmits(d));
    }
    g.on_round_end();
    const GateDecision d = g.decide(agent, f, {});
    EXPECT_FALSE(d.action) << "frame " << f;  // the gate's own choice is kept for the learner
    EXPECT_DOUBLE_EQ(d.log_prob, 0.0);        // log P(hold) under random:0
    EXPECT_TRUE(d.forced) << "frame " << f;
    EXPECT_TRUE(Gate::transmits(d));
    g.on_sent(agent, f++);
  }
}

// The external gate (the Python environment's): it observes as the policy gate does, takes the
// action given from outside, and the same floor overrules it.
TEST(Gate, AnExternalGateTakesTheGivenActionUnderTheSameFloor) {
  Scenario s = one_task();
  s.nodes.floor_rounds = 2;
  AllocationAgent agent(s, 0, {});
  agent.compute(1);
  GateOptions external;
  external.kind = GateKind::kExternal;
  Gate g(external, s, 0, 1, 0);
  EXPECT_THROW(g.decide(agent, 1, {}), std::logic_error);
  std::vector<bool> forced;
  for (int f = 1; f <= 4; ++f) {
    g.on_round_end();
    const Observation o = g.observe(agent, f, {});
    EXPECT_TRUE(((o.array() >= 0) && (o.array() <= 1)).all());
    const GateDecision d = g.decide_external(f, o, /*action=*/f == 4);
    EXPECT_EQ(d.observation, o);
    EXPECT_EQ(d.action, f == 4);
    forced.push_back(d.forced);
    if (Gate::transmits(d)) g.on_sent(agent, f);
  }
  EXPECT_EQ(forced, (std::vector<bool>{false, false, true, false}));
}

TEST(Gate, OnlyTheScenarioTurnsTheSafetyFloorOff) {
  Scenario s = one_task();
  EXPECT_EQ(s.nodes.floor_rounds, 20);  // the default (README, "The safety floor")
  AllocationAgent agent(s, 0, {});
  agent.compute(1);
  GateOptions silent;
  silent.kind = GateKind::kPolicy;
  GatePolicy policy = GatePolicy::initial({kObservationSize, 4, 1}, 1);
  Eigen::VectorXd p = policy.actor().parameters();
  p.setZero();
  p(p.size() - 1) = -20.0;  // P(transmit) ~ 2e-9
  ASSERT_TRUE(policy.mutable_actor().set_parameters(p).ok());
  silent.policy = std::make_shared<const GatePolicy>(policy);
  silent.greedy = true;
  Gate on(silent, s, 0, 1, 10);
  s.nodes.floor_rounds = 0;
  Gate off(silent, s, 0, 1, 10);
  int forced_on = 0, forced_off = 0;
  for (int f = 1; f <= 105; ++f) {
    on.on_round_end();
    off.on_round_end();
    const GateDecision a = on.decide(agent, f, {}), b = off.decide(agent, f, {});
    EXPECT_FALSE(a.action);
    EXPECT_FALSE(b.action);
    if (a.forced) {
      ++forced_on;
      on.on_sent(agent, f);
    }
    forced_off += b.forced;
  }
  EXPECT_EQ(forced_on, 5);  // rounds 21, 42, 63, 84, 105
  EXPECT_EQ(forced_off, 0);
}

// always and full never hold back; the event gate holds for fewer than its refresh period (10
// rounds), below the default K: the floor never changes what they send.
TEST(Gate, TheDefaultSafetyFloorNeverOverrulesTheBaselineGates) {
  const Scenario s = one_task();
  AllocationAgent agent(s, 0, {});
  agent.compute(1);
  for (GateKind kind : {GateKind::kAlways, GateKind::kFull, GateKind::kEvent}) {
    GateOptions o;
    o.kind = kind;
    Gate g(o, s, 0, 1, 10);
    int sent = 0;
    for (int f = 1; f <= 300; ++f) {
      g.on_round_end();
      const GateDecision d = g.decide(agent, f, {});
      EXPECT_FALSE(d.forced) << "kind " << static_cast<int>(kind) << " frame " << f;
      if (Gate::transmits(d)) {
        g.on_sent(agent, f);
        ++sent;
      }
    }
    EXPECT_EQ(sent, kind == GateKind::kEvent ? 30 : 300);  // the change, then every 10th round
  }
}

TEST(Gate, RandomAndPolicyGatesRecordTheLogProbabilityOfTheirAction) {
  const Scenario s = one_task();
  AllocationAgent agent(s, 0, {});
  agent.compute(1);
  GateOptions random;
  random.kind = GateKind::kRandom;
  random.probability = 0.25;
  Gate r(random, s, 0, 5, 0);
  GateOptions policy;
  policy.kind = GateKind::kPolicy;
  policy.policy =
      std::make_shared<const GatePolicy>(GatePolicy::initial({kObservationSize, 8, 1}, 2));
  Gate p(policy, s, 0, 5, 0);
  for (int f = 1; f <= 50; ++f) {
    const GateDecision d = r.decide(agent, f, {});
    EXPECT_EQ(d.frame, f);
    EXPECT_DOUBLE_EQ(d.log_prob, std::log(d.action ? 0.25 : 0.75));
    const GateDecision e = p.decide(agent, f, {});
    const double pt = policy.policy->transmit_probability(e.observation);
    EXPECT_DOUBLE_EQ(e.log_prob, std::log(e.action ? pt : 1 - pt));
    EXPECT_EQ(e.bytes, 0);
  }
  GateOptions always;
  const GateDecision a = Gate(always, s, 0, 5, 0).decide(agent, 1, {});
  EXPECT_TRUE(a.action);
  EXPECT_EQ(a.log_prob, 0.0);
  EXPECT_TRUE(Gate(parse_gate("full").value(), s, 0, 5, 0).sends_everything());
  EXPECT_FALSE(Gate(always, s, 0, 5, 0).sends_everything());
}

}  // namespace
}  // namespace tacc::agent
