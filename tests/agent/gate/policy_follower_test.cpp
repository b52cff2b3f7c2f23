#include "agent/gate/policy_follower.hpp"

#include <gtest/gtest.h>

namespace tacc::agent {
namespace {

std::string serialized(const GatePolicy& p, uint64_t version) {
  return p.to_proto(version, "test").SerializeAsString();
}

TEST(PolicyFollower, KeepsTheNewestValidWeightsAndRefusesBadOnesWithTheReason) {
  const auto a = GatePolicy::initial({kObservationSize, 8, 1}, 1);
  const auto b = GatePolicy::initial({kObservationSize, 8, 1}, 2);
  PolicyFollower f;
  EXPECT_EQ(f.current(), nullptr);
  ASSERT_TRUE(f.offer(serialized(a, 1), 1));
  EXPECT_EQ(f.version(), 1u);
  const auto kept = f.current();
  Observation o = Observation::Constant(0.3);
  const double pa = kept->transmit_probability(o);

  // A corrupted sample: one byte flipped -> checksum or parse failure; the policy stays.
  std::string bad = serialized(b, 2);
  bad[bad.size() / 2] ^= 0x21;
  auto st = f.offer(bad, 2);
  EXPECT_FALSE(st);
  EXPECT_NE(st.message().find("version 2"), std::string::npos) << st.message();
  EXPECT_EQ(f.version(), 1u);
  EXPECT_EQ(f.current(), kept);

  // Not a Policy at all, an old version, and a version that disagrees with its content.
  EXPECT_FALSE(f.offer("garbage", 3));
  EXPECT_FALSE(f.offer(serialized(b, 1), 1));
  auto mismatch = f.offer(serialized(b, 7), 8);
  EXPECT_FALSE(mismatch);
  EXPECT_NE(mismatch.message().find("says version 7"), std::string::npos) << mismatch.message();
  EXPECT_EQ(f.current()->transmit_probability(o), pa);

  ASSERT_TRUE(f.offer(serialized(b, 5), 5));  // versions may skip
  EXPECT_EQ(f.version(), 5u);
  EXPECT_NE(f.current()->transmit_probability(o), pa);
}

TEST(PolicyFollower, StartsFromThePolicyFileAsVersionZero) {
  auto file = std::make_shared<const GatePolicy>(GatePolicy::initial({kObservationSize, 4, 1}, 3));
  PolicyFollower f(file);
  EXPECT_EQ(f.current(), file);
  EXPECT_EQ(f.version(), 0u);
  EXPECT_FALSE(f.offer(serialized(*file, 0), 0));
}

}  // namespace
}  // namespace tacc::agent
