#include "agent/dds/contract.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::agent {
namespace {

std::string read(const std::string& path) {
  std::ifstream in(std::string(TACC_SOURCE_DIR) + "/" + path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool defines(const std::string& xml, const std::string& tag, const char* profile) {
  return xml.find("<" + tag + " profile_name=\"" + profile + "\">") != std::string::npos;
}

TEST(DdsContract, EveryEndpointProfileIsInTheQosFile) {
  const std::string qos = read("launch/dds/tacc_qos.xml");
  ASSERT_FALSE(qos.empty());
  for (const char* w :
       {kFrameWriterProfile, kStateWriterProfile, kWeightsWriterProfile, kExperienceWriterProfile})
    EXPECT_TRUE(defines(qos, "data_writer", w)) << w;
  for (const char* r :
       {kFrameReaderProfile, kStateReaderProfile, kWeightsReaderProfile, kExperienceReaderProfile})
    EXPECT_TRUE(defines(qos, "data_reader", r)) << r;
}

TEST(DdsContract, EveryShippedProfilesFileHasTheParticipantProfile) {
  for (const char* file : {"launch/dds/tacc_profiles.xml", "launch/dds/remote_example.xml"})
    EXPECT_TRUE(defines(read(file), "participant", kParticipantProfile)) << file;
}

TEST(DdsContract, TopicsAndCodesAreTheDocumentedOnes) {
  EXPECT_EQ(downlink_topic(0), "tacc_downlink_0");
  EXPECT_EQ(downlink_topic(17), "tacc_downlink_17");
  EXPECT_STREQ(kUplinkTopic, "tacc_uplink");
  EXPECT_STREQ(kControlTopic, "tacc_control");
  EXPECT_STREQ(kHeartbeatTopic, "tacc_heartbeat");
  EXPECT_STREQ(kPolicyWeightsTopic, "tacc_policy_weights");
  EXPECT_STREQ(kExperienceTopic, "tacc_experience");
  // Fixed on the wire: agents and channels of other builds must agree.
  EXPECT_EQ(kCommandStart, 1);
  EXPECT_EQ(kCommandStop, 2);
  EXPECT_EQ(kCommandShutdown, 3);
  EXPECT_EQ(kHeartbeatConnected, 1);
  EXPECT_EQ(kHeartbeatReady, 2);
  EXPECT_EQ(kExperienceDecision, 1);
  EXPECT_EQ(kExperienceEpisodeEnd, 2);
  EXPECT_EQ(kMaxWireMessageBytes, 16000u);
  EXPECT_EQ(kMaxDeliveriesPerFrame, 256u);
  EXPECT_EQ(kMaxPolicyBytes, 262144u);
}

}  // namespace
}  // namespace tacc::agent
