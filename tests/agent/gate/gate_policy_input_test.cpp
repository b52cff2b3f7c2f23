// Policy files as untrusted input (issue 11): a size limit (--gate policy:/dev/zero is refused
// after 16 MiB), and 1200 seeded mutations of the shipped policy, half of them re-checksummed so
// that they reach the shape and value checks: each loads or is refused as corrupt, never a crash.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <string>

#include "agent/gate/gate_policy.hpp"
#include "tests/fuzz/mutations.hpp"

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::agent {
namespace {

std::string shipped_policy() {
  std::ifstream in(std::string(TACC_SOURCE_DIR) + "/launch/policies/sar_10uav_20tasks.pb",
                   std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(PolicyInput, DevZeroIsRefusedAtTheSizeLimitWithBoundedMemory) {
  const long before = tacc::testing::peak_rss_mib();
  auto r = GatePolicy::load("/dev/zero");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Code::kCorruption);
  EXPECT_EQ(exit_code(r.error()), 2);
  EXPECT_EQ(r.error().message, "/dev/zero: policy file larger than the limit of 16777216 bytes");
  EXPECT_LT(tacc::testing::peak_rss_mib() - before, 64);
}

TEST(PolicyInput, AShapeBeyondTheLimitIsRefused) {
  auto good = GatePolicy::parse(shipped_policy());
  ASSERT_TRUE(good) << good.error().message;
  idl::Policy p = good->to_proto();
  p.mutable_actor()->set_hidden(kMaxPolicyHidden + 1);
  p.set_checksum(policy_checksum(p));
  auto r = GatePolicy::from_proto(p);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("actor shape 12x1025x2"), std::string::npos)
      << r.error().message;
}

// Found by the mutations below: a policy re-checksummed around weights of 1e300 or a variance of
// 1e-320 loaded, and single-precision inference answered NaN (1e300 is inf as a float).
TEST(PolicyInput, ValuesThatOverflowFloatInferenceAreRefused) {
  auto good = GatePolicy::parse(shipped_policy());
  ASSERT_TRUE(good) << good.error().message;
  auto refused = [](idl::Policy p, const std::string& why) {
    p.set_checksum(policy_checksum(p));
    auto r = GatePolicy::from_proto(p);
    ASSERT_FALSE(r) << why;
    EXPECT_EQ(r.error().code, Code::kCorruption);
    EXPECT_NE(r.error().message.find(why), std::string::npos) << r.error().message;
  };
  idl::Policy p = good->to_proto();
  p.mutable_actor()->set_parameters(5, 1e300);
  refused(p, "actor.parameters[5] is");
  p = good->to_proto();
  p.mutable_normalization()->set_variance(2, 1e-320);
  refused(p, "normalization.variance[2] is");
  p = good->to_proto();
  p.mutable_normalization()->set_mean(0, -1e200);
  refused(p, "normalization.mean[0]");
  p = good->to_proto();
  p.mutable_normalization()->set_count(-1);
  refused(p, "normalization.count");
}

TEST(PolicyInput, MutatedPoliciesLoadOrAreRefused) {
  const long before = tacc::testing::peak_rss_mib();
  const std::string good = shipped_policy();
  ASSERT_TRUE(GatePolicy::parse(good));
  std::mt19937_64 rng(31);
  int refused = 0, loaded = 0;
  auto judge = [&](const Result<GatePolicy>& r) {
    if (r) {
      ++loaded;
      Observation o = Observation::Zero();
      const double p = r->transmit_probability(o);
      EXPECT_TRUE(p >= 0 && p <= 1) << p;
    } else {
      ++refused;
      EXPECT_EQ(r.error().code, Code::kCorruption) << r.error().message;
    }
  };
  for (int i = 0; i < 600; ++i) judge(GatePolicy::parse(tacc::testing::mutate_bytes(good, rng)));
  // Re-checksummed: the mutation must be caught by what the checksum does not cover.
  for (int i = 0; i < 600; ++i) {
    idl::Policy p;
    if (!p.ParseFromString(tacc::testing::mutate_bytes(good, rng))) {
      ++refused;
      continue;
    }
    p.set_checksum(policy_checksum(p));
    judge(GatePolicy::from_proto(p));
  }
  EXPECT_GT(refused, 600);
  EXPECT_LT(tacc::testing::peak_rss_mib() - before, 256);
  std::cout << "mutated policies: " << refused << " refused, " << loaded << " loaded\n";
}

}  // namespace
}  // namespace tacc::agent
