#include "agent/gate/gate_policy.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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
