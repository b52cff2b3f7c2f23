#include "agent/dds/contract.hpp"

namespace tacc::agent {

std::string downlink_topic(int node) { return "tacc_downlink_" + std::to_string(node); }

std::string node_partition(int node) { return "tacc_node_" + std::to_string(node); }
std::string node_partitions() { return "tacc_node_*"; }

const std::vector<TopicRoute>& topic_routes() {
  static const std::vector<TopicRoute> routes{
      {[](int) { return std::string(kUplinkTopic); }, false, TopicSide::kNode},
      {[](int) { return std::string(kHeartbeatTopic); }, false, TopicSide::kNode},
      {[](int) { return std::string(kExperienceTopic); }, false, TopicSide::kNode},
      {downlink_topic, true, TopicSide::kChannel},
      {[](int) { return std::string(kControlTopic); }, false, TopicSide::kChannel},
      {[](int) { return std::string(kPolicyWeightsTopic); }, false, TopicSide::kChannel},
  };
  return routes;
}

}  // namespace tacc::agent
