#include "agent/gate/features.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "agent/gate/gate_policy.hpp"
#include "idl/policy.pb.h"

namespace tacc::agent {
namespace {

idl::Policy read_policy(const std::string& name) {
  std::ifstream in(std::string(TACC_SOURCE_DIR) + "/launch/policies/" + name, std::ios::binary);
  std::stringstream buf;
  buf << in.rdbuf();
  idl::Policy p;
  EXPECT_TRUE(p.ParseFromString(buf.str())) << name;
  return p;
}

// The shipped policies were trained on the features in this order: the enum, its name table and
// the files' observation_spec must agree entry by entry.
TEST(Features, NamesAndOrderAreThoseOfTheShippedPolicies) {
  for (const char* file : {"swarm_30uav.pb", "sar_10uav_20tasks.pb"}) {
    const idl::Policy p = read_policy(file);
    ASSERT_EQ(p.observation_spec_size(), kObservationSize) << file;
    for (int i = 0; i < kObservationSize; ++i) {
      EXPECT_EQ(p.observation_spec(i), kFeatureNames[i]) << file << " [" << i << "]";
      EXPECT_EQ(p.observation_spec(i), feature_name(static_cast<Feature>(i))) << file;
    }
  }
  // Spot checks of the enum against the names (the definitions in observation.hpp use both).
  EXPECT_EQ(feature_name(Feature::kBkCliqueShare), "bk_clique_share");
  EXPECT_EQ(feature_name(Feature::kDisagreeShare), "disagree_share");
  EXPECT_EQ(feature_name(Feature::kVomChangeShare), "vom_change_share");
  EXPECT_EQ(feature_name(Feature::kStaleness), "staleness");
  EXPECT_EQ(feature_name(Feature::kTime), "time");
  EXPECT_EQ(feature_name(Feature::kQueueFill), "queue_fill");
  EXPECT_EQ(feature_name(Feature::kSlotOccupancy), "slot_occupancy");
  EXPECT_EQ(feature_name(Feature::kLastDelivered), "last_delivered");
  EXPECT_EQ(feature_name(Feature::kChangedSinceSend), "changed_since_send");
  EXPECT_EQ(feature_name(Feature::kRefreshProgress), "refresh_progress");
  EXPECT_EQ(feature_name(Feature::kChangedEntriesShare), "changed_entries_share");
  EXPECT_EQ(feature_name(Feature::kOutgoingShare), "outgoing_share");
  EXPECT_EQ(std::set<std::string_view>(kFeatureNames.begin(), kFeatureNames.end()).size(),
            static_cast<size_t>(kObservationSize));
}

// launch/policies/tacc_general.pb, the name issue 12 gives the general gate, is the default
// general gate's file byte for byte (launch/policies/README.md): when the default changes, both
// change together.
TEST(Features, TheShippedGeneralGateIsTheDefaultOne) {
  const auto bytes = [](const std::string& name) {
    std::ifstream in(std::string(TACC_SOURCE_DIR) + "/launch/policies/" + name, std::ios::binary);
    std::stringstream buf;
    buf << in.rdbuf();
    return buf.str();
  };
  const std::string general = bytes("tacc_general.pb");
  ASSERT_FALSE(general.empty());
  EXPECT_EQ(general, bytes("tacc_general9.pb"));
  EXPECT_TRUE(GatePolicy::from_proto(read_policy("tacc_general.pb")).ok());
}

// What a policy writes is what it reads back, and what the shipped files hold.
TEST(Features, APolicyFileListsTheFeatureNames) {
  const idl::Policy p = GatePolicy::initial({kObservationSize, 4, 1}, 1).to_proto();
  ASSERT_EQ(p.observation_spec_size(), kObservationSize);
  for (int i = 0; i < kObservationSize; ++i) EXPECT_EQ(p.observation_spec(i), kFeatureNames[i]);
}

TEST(Features, AccessByNameIsAccessByIndex) {
  Observation o = Observation::Zero();
  feature(o, Feature::kQueueFill) = 0.25;
  feature(o, Feature::kOutgoingShare) = 1.0;
  EXPECT_EQ(o(5), 0.25);
  EXPECT_EQ(o(11), 1.0);
  const Observation& c = o;
  EXPECT_EQ(feature(c, Feature::kQueueFill), 0.25);
  EXPECT_EQ(o.sum(), 1.25);
}

}  // namespace
}  // namespace tacc::agent
