// Ensembles and the news-fits rule in a policy file (idl/policy.proto members, news_fits).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "agent/gate/gate_policy.hpp"

namespace tacc::agent {
namespace {

namespace fs = std::filesystem;

GatePolicy network(uint64_t seed, FeatureSet set = kLatestFeatureSet) {
  GatePolicy g = GatePolicy::initial({kObservationSize, 8, 2}, seed, set);
  g.mutable_actor().initialize(seed + 100, 1.0);  // far from 0.5: members differ
  EXPECT_TRUE(
      g.set_normalization(Observation::Constant(0.1 * seed), Observation::Constant(0.5), 10).ok());
  return g;
}

std::vector<idl::Policy> files(std::initializer_list<uint64_t> seeds) {
  std::vector<idl::Policy> out;
  for (uint64_t s : seeds) out.push_back(network(s).to_proto(s, "member " + std::to_string(s)));
  return out;
}

TEST(GatePolicyEnsemble, ItsProbabilityIsTheMeanOfItsMembersAndSurvivesAFile) {
  auto e = GatePolicy::ensemble(files({1, 2, 3}));
  ASSERT_TRUE(e.ok()) << e.error().message;
  EXPECT_TRUE(e->is_ensemble());
  EXPECT_EQ(e->ensemble_size(), 3);
  const fs::path file =
      fs::temp_directory_path() / ("tacc_ensemble_" + std::to_string(::getpid()) + ".pb");
  ASSERT_TRUE(e->save(file.string(), 80, "tacc_trainer --restarts 3").ok());
  auto back = GatePolicy::load(file.string());
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->ensemble_size(), 3);
  GatePolicy::Workspace ws;  // one workspace serves the whole ensemble
  for (int i = 0; i < 20; ++i) {
    const Observation o = Observation::Random().cwiseAbs();
    const double mean = (network(1).transmit_probability(o) + network(2).transmit_probability(o) +
                         network(3).transmit_probability(o)) / 3;
    EXPECT_NEAR(e->transmit_probability(o), mean, 1e-6);
    EXPECT_DOUBLE_EQ(back->transmit_probability(o, ws), e->transmit_probability(o));
  }
  // The members are kept verbatim: each with its own version, trained_by and checksum.
  const idl::Policy p = back->to_proto(80, "again");
  EXPECT_EQ(p.format_version(), kPolicyEnsembleFormatVersion);
  ASSERT_EQ(p.members_size(), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(p.members(i).SerializeAsString(), files({1, 2, 3})[i].SerializeAsString()) << i;
  }
  fs::remove(file);
}

TEST(GatePolicyEnsemble, AChangedEnsembleChangesEveryMemberAndIsWrittenAnew) {
  const GatePolicy e = *GatePolicy::ensemble(files({1, 2}));
  const GatePolicy moved = e.with_greedy_threshold(0.2);
  const Observation o = Observation::Constant(0.3);
  const double expected = (network(1).with_greedy_threshold(0.2).transmit_probability(o) +
                           network(2).with_greedy_threshold(0.2).transmit_probability(o)) / 2;
  EXPECT_NEAR(moved.transmit_probability(o), expected, 1e-6);
  auto back = GatePolicy::from_proto(moved.to_proto(5, "moved"));
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_NEAR(back->transmit_probability(o), expected, 1e-6);
  const GatePolicy cut = e.without_feature(3);
  for (const GatePolicy& m : cut.members())
    EXPECT_TRUE((m.actor().parameters().segment(3 * 8, 8).array() == 0).all());
  EXPECT_TRUE((cut.actor().parameters().segment(3 * 8, 8).array() == 0).all());
}

// The first member is the file's own network: new normalisation statistics (the Python
// package's Policy.set_normalization) are written into it too, so the file reads back.
TEST(GatePolicyEnsemble, NewNormalisationStatisticsReachTheFirstMember) {
  GatePolicy e = *GatePolicy::ensemble(files({1, 2}));
  ASSERT_TRUE(e.set_normalization(Observation::Constant(0.4), Observation::Constant(2.0), 5).ok());
  auto back = GatePolicy::from_proto(e.to_proto(1, "edited"));
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->ensemble_size(), 2);
  EXPECT_EQ(back->mean(), Observation::Constant(0.4));
  const Observation o = Observation::Constant(0.3);
  EXPECT_DOUBLE_EQ(back->transmit_probability(o), e.transmit_probability(o));
}

TEST(GatePolicyEnsemble, TheNewsFitsRuleIsASettingOfTheFile) {
  const GatePolicy single = network(1);
  EXPECT_FALSE(single.news_fits());
  EXPECT_EQ(single.to_proto().format_version(), kPolicyFormatVersion);
  const GatePolicy on = single.with_news_fits(true);
  const idl::Policy p = on.to_proto(3, "x");
  EXPECT_EQ(p.format_version(), kPolicyEnsembleFormatVersion);  // older builds refuse it
  EXPECT_TRUE(p.news_fits());
  auto back = GatePolicy::from_proto(p);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_TRUE(back->news_fits());
  EXPECT_FALSE(back->is_ensemble());
  const Observation o = Observation::Constant(0.4);
  EXPECT_DOUBLE_EQ(back->transmit_probability(o), single.transmit_probability(o));
  EXPECT_TRUE(GatePolicy::ensemble(files({1, 2}))->with_news_fits(true).news_fits());
}

TEST(GatePolicyEnsemble, BadEnsemblesAreRefusedWithTheReason) {
  auto refused = [](idl::Policy p, const std::string& why) {
    p.set_checksum(policy_checksum(p));
    auto r = GatePolicy::from_proto(p);
    ASSERT_FALSE(r.ok()) << why;
    EXPECT_NE(r.error().message.find(why), std::string::npos) << r.error().message;
  };
  const idl::Policy good = GatePolicy::ensemble(files({1, 2, 3}))->to_proto(1, "e");
  ASSERT_TRUE(GatePolicy::from_proto(good).ok());
  idl::Policy p = good;
  p.set_format_version(1);
  refused(p, "format_version 1 cannot carry members or news_fits");
  p = network(1).to_proto();
  p.set_format_version(2);
  refused(p, "format_version 2 without members or news_fits");
  p = good;
  p.mutable_members()->DeleteSubrange(1, 2);
  refused(p, "an ensemble has 2 to 64 members, this one 1");
  p = good;
  *p.mutable_members(1) = good;  // an ensemble inside
  refused(p, "members[1]: a member is a single policy of format_version 1, not 2");
  p = good;
  p.mutable_members(2)->mutable_actor()->set_parameters(0, 0.5);  // without its checksum
  refused(p, "members[2]: policy refused: checksum mismatch");
  p = good;
  *p.mutable_members(0) = network(7).to_proto();
  refused(p, "members[0]: differs from the policy's own network");
  p = good;
  *p.mutable_members(1) = network(2, FeatureSet::kV2).to_proto();
  refused(p, "members[1]: feature set 2, the ensemble's is 3");
  // Building one: too few, and members that are not single policies or do not fit together.
  auto one = GatePolicy::ensemble(files({1}));
  ASSERT_FALSE(one.ok());
  EXPECT_NE(one.error().message.find("2 to 64 members, not 1"), std::string::npos);
  auto nested = GatePolicy::ensemble({good, files({2})[0]});
  ASSERT_FALSE(nested.ok());
  EXPECT_NE(nested.error().message.find("member 1: not a single policy"), std::string::npos);
  auto mixed = GatePolicy::ensemble({files({1})[0], network(2, FeatureSet::kV2).to_proto()});
  ASSERT_FALSE(mixed.ok());
  EXPECT_NE(mixed.error().message.find("feature set 2"), std::string::npos)
      << mixed.error().message;
}

}  // namespace
}  // namespace tacc::agent
