#include "agent/gate/gate_policy.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

namespace tacc::agent {
namespace {

namespace fs = std::filesystem;

GatePolicy trained_like() {
  GatePolicy g = GatePolicy::initial({kObservationSize, 16, 2}, 4);
  g.mutable_actor().initialize(9, 1.0);  // not near 0.5: decisions differ by observation
  Observation mean = Observation::Constant(0.2), var = Observation::Constant(0.5);
  EXPECT_TRUE(g.set_normalization(mean, var, 100).ok());
  return g;
}

TEST(GatePolicy, StartsNearAFairCoinAndDecidesBySampleOrGreedily) {
  const GatePolicy g = GatePolicy::initial({kObservationSize, 64, 2}, 1);
  Observation o = Observation::Constant(0.3);
  EXPECT_NEAR(g.transmit_probability(o), 0.5, 0.05);
  const GatePolicy t = trained_like();
  Rng rng(3);
  int sent = 0;
  for (int i = 0; i < 20000; ++i) sent += t.decide(o, rng, false);
  const double p = t.transmit_probability(o);
  EXPECT_NEAR(sent / 20000.0, p, 0.015);  // binomial: sd <= 0.0036
  EXPECT_EQ(t.decide(o, rng, true), p >= 0.5);
}

std::vector<Observation> random_observations(int n, uint64_t seed) {
  Rng rng(seed);
  std::vector<Observation> out(n);
  for (Observation& o : out)
    for (int k = 0; k < kObservationSize; ++k) o(k) = rng.uniform();
  return out;
}

// The probabilities and sampled decisions of one caller: with its own workspace, or with the
// thread's (own_workspace = false).
struct Calls {
  std::vector<double> p;
  std::vector<bool> decided;
};
Calls run(const GatePolicy& g, const std::vector<Observation>& obs, uint64_t seed,
          bool own_workspace) {
  Calls out;
  Rng rng(seed);
  GatePolicy::Workspace ws;
  for (const Observation& o : obs) {
    out.p.push_back(own_workspace ? g.transmit_probability(o, ws) : g.transmit_probability(o));
    out.decided.push_back(own_workspace ? g.decide(o, rng, false, ws) : g.decide(o, rng, false));
  }
  return out;
}

// One const policy shared by two threads, with no copy: each thread decides exactly as the same
// calls do one after the other.
TEST(GatePolicy, ASharedConstPolicyDecidesTheSameFromTwoThreadsAsSequentially) {
  const GatePolicy g = trained_like();
  const std::vector<Observation> obs = random_observations(5000, 8);
  for (bool own_workspace : {true, false}) {
    const Calls first = run(g, obs, 1, own_workspace), second = run(g, obs, 2, own_workspace);
    Calls a, b;
    std::thread ta([&] { a = run(g, obs, 1, own_workspace); });
    std::thread tb([&] { b = run(g, obs, 2, own_workspace); });
    ta.join();
    tb.join();
    EXPECT_EQ(a.p, first.p) << own_workspace;
    EXPECT_EQ(a.decided, first.decided) << own_workspace;
    EXPECT_EQ(b.p, second.p) << own_workspace;
    EXPECT_EQ(b.decided, second.decided) << own_workspace;
  }
}

// A workspace serves whichever policy it is handed, and notices a change made to the weights.
TEST(GatePolicy, AWorkspaceFollowsThePolicyItIsHandedAndItsChanges) {
  const GatePolicy g = trained_like();
  GatePolicy h = GatePolicy::initial({kObservationSize, 8, 3}, 5);
  h.mutable_actor().initialize(6, 1.0);
  const std::vector<Observation> obs = random_observations(20, 9);
  GatePolicy::Workspace shared, for_g, for_h;
  for (const Observation& o : obs) {
    EXPECT_EQ(g.transmit_probability(o, shared), g.transmit_probability(o, for_g));
    EXPECT_EQ(h.transmit_probability(o, shared), h.transmit_probability(o, for_h));
  }
  const GatePolicy copy = h;  // the same weights: the workspace's copy is still good
  EXPECT_EQ(copy.transmit_probability(obs[0], for_h), h.transmit_probability(obs[0], for_h));
  const double before = h.transmit_probability(obs[0], for_h);
  h.mutable_actor().mutable_parameters().array() += 0.1;  // a change through mutable_actor()
  const double after = h.transmit_probability(obs[0], for_h);
  EXPECT_NE(after, before);
  GatePolicy::Workspace fresh;
  EXPECT_EQ(after, h.transmit_probability(obs[0], fresh));
  EXPECT_EQ(before, copy.transmit_probability(obs[0], fresh));
}

// A threshold t moves the greedy rule to P(transmit) > t and leaves 0.5 as it is.
TEST(GatePolicy, AGreedyThresholdMovesTheRuleToTheGivenProbability) {
  const GatePolicy policy = GatePolicy::initial({kObservationSize, 8, 2}, 3);
  Rng rng(1);
  for (int i = 0; i < 50; ++i) {
    Observation o = Observation::Random().cwiseAbs();
    const double p = policy.transmit_probability(o);
    for (double t : {0.1, 0.3, 0.5, 0.7}) {
      const GatePolicy g = policy.with_greedy_threshold(t);
      // The logit moves by log((1-t)/t): p' = p / (p + (1-p) t / (1-t)).
      const double moved = p / (p + (1 - p) * t / (1 - t));
      EXPECT_NEAR(g.transmit_probability(o), moved, 1e-5) << t;
      if (std::fabs(p - t) > 1e-6) {
        EXPECT_EQ(g.decide(o, rng, true), p > t) << p << " " << t;
      }
    }
  }
  EXPECT_EQ(policy.with_greedy_threshold(0.5).actor().parameters(), policy.actor().parameters());
}

TEST(GatePolicy, SaveAndLoadRoundTrip) {
  const fs::path file =
      fs::temp_directory_path() / ("tacc_policy_" + std::to_string(::getpid()) + ".pb");
  const GatePolicy g = trained_like();
  ASSERT_TRUE(g.save(file.string(), 7, "test").ok());
  auto back = GatePolicy::load(file.string());
  ASSERT_TRUE(back.ok()) << back.error().message;
  const Observation o = Observation::LinSpaced(-1, 1);
  EXPECT_DOUBLE_EQ(back->transmit_probability(o), g.transmit_probability(o));
  fs::remove(file);
}

TEST(GatePolicy, AFileRecordsItsFeatureSetAndOlderFilesReadAsTheFirst) {
  const GatePolicy v1 = GatePolicy::initial({kObservationSize, 4, 1}, 3);
  const GatePolicy v2 = GatePolicy::initial({kObservationSize, 4, 1}, 3, FeatureSet::kV2);
  EXPECT_EQ(v1.feature_set(), FeatureSet::kV1);
  const idl::Policy p1 = v1.to_proto(1), p2 = v2.to_proto(1);
  // The first set's files stay as they were written before the field existed.
  EXPECT_EQ(p1.feature_set(), 0u);
  EXPECT_EQ(p1.observation_spec(4), "time");
  EXPECT_EQ(p2.feature_set(), 2u);
  EXPECT_EQ(p2.observation_spec(4), "floor_progress");
  EXPECT_EQ(p2.observation_spec_size(), feature_count(FeatureSet::kV2));
  auto back = GatePolicy::from_proto(p2);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->feature_set(), FeatureSet::kV2);
  auto old = GatePolicy::from_proto(p1);
  ASSERT_TRUE(old.ok());
  EXPECT_EQ(old->feature_set(), FeatureSet::kV1);
  // A set's names must match the set recorded; an unknown set is refused.
  idl::Policy mixed = p2;
  mixed.set_feature_set(1);
  mixed.set_checksum(policy_checksum(mixed));
  auto r = GatePolicy::from_proto(mixed);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("expected 'bk_clique_share' (feature set 1)"),
            std::string::npos)
      << r.error().message;
  // Set 3 replaces staleness by reception_share: set 2's names under set 3 are refused.
  idl::Policy relabelled = p2;
  relabelled.set_feature_set(3);
  relabelled.set_checksum(policy_checksum(relabelled));
  r = GatePolicy::from_proto(relabelled);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("observation_spec[3] is 'staleness', expected "
                                   "'reception_share' (feature set 3)"),
            std::string::npos)
      << r.error().message;
  const GatePolicy v3 = GatePolicy::initial({kObservationSize, 4, 1}, 3, FeatureSet::kV3);
  const idl::Policy p3 = v3.to_proto(1);
  EXPECT_EQ(p3.feature_set(), 3u);
  EXPECT_EQ(p3.observation_spec(3), "reception_share");
  EXPECT_EQ(p3.observation_spec(4), "floor_progress");
  auto back3 = GatePolicy::from_proto(p3);
  ASSERT_TRUE(back3.ok()) << back3.error().message;
  EXPECT_EQ(back3->feature_set(), FeatureSet::kV3);
  idl::Policy future = p3;
  future.set_feature_set(4);
  future.set_checksum(policy_checksum(future));
  r = GatePolicy::from_proto(future);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("feature_set 4, this build reads 1 to 3"), std::string::npos)
      << r.error().message;
}

TEST(GatePolicy, CorruptOrMismatchedPoliciesAreRefusedWithTheReason) {
  const idl::Policy good = trained_like().to_proto(1);
  ASSERT_TRUE(GatePolicy::from_proto(good).ok());
  auto refused = [](idl::Policy p, bool rechecksum, const std::string& why) {
    if (rechecksum) p.set_checksum(policy_checksum(p));
    auto r = GatePolicy::from_proto(p);
    ASSERT_FALSE(r.ok()) << why;
    EXPECT_NE(r.error().message.find(why), std::string::npos) << r.error().message;
  };
  idl::Policy p = good;
  p.mutable_actor()->set_parameters(3, 0.123);  // a flipped weight
  refused(p, false, "checksum mismatch");
  p = good;
  p.set_format_version(2);
  refused(p, true, "format_version 2");
  p = good;
  p.set_observation_spec(2, "something_else");
  refused(p, true, "observation_spec[2]");
  p = good;
  p.mutable_actor()->mutable_parameters()->RemoveLast();
  refused(p, true, "parameters, its shape needs");
  p = good;
  p.mutable_actor()->set_parameters(0, std::nan(""));
  refused(p, true, "non-finite");
  p = good;
  p.mutable_normalization()->set_variance(1, 0.0);
  refused(p, true, "positive variances");

  // A damaged file: refused, and the caller's policy is untouched.
  const fs::path file =
      fs::temp_directory_path() / ("tacc_policy_bad_" + std::to_string(::getpid()) + ".pb");
  std::string bytes = good.SerializeAsString();
  bytes[bytes.size() / 2] ^= 0x40;
  std::ofstream(file, std::ios::binary) << bytes;
  auto bad = GatePolicy::load(file.string());
  EXPECT_FALSE(bad.ok());
  fs::remove(file);
  EXPECT_FALSE(GatePolicy::load("/nonexistent/policy.pb").ok());
}

}  // namespace
}  // namespace tacc::agent
