// The DDS contract between tacc_channel, tacc_agent and tacc_trainer, in one place: the topics,
// the QoS profiles of launch/dds/tacc_qos.xml each endpoint is created with, the codes of the
// command, state and kind fields, and the bounds of the wire types. The numbers are declared once,
// as constants of idl/tacc_dds.idl; this header names them for C++ and checks at compile time
// that the generated types are what the code relies on.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "agent/gate/gate_policy.hpp"
#include "agent/scenario/scenario.hpp"
#include "idl/dds/tacc_dds.h"

namespace tacc::agent {

// Topics. Who writes -> who reads, and the profiles of both ends.
inline constexpr const char* kUplinkTopic = "tacc_uplink";        // agents -> channel, frame
inline constexpr const char* kControlTopic = "tacc_control";      // channel -> agents, state
inline constexpr const char* kHeartbeatTopic = "tacc_heartbeat";  // agents -> channel, state
inline constexpr const char* kPolicyWeightsTopic = "tacc_policy_weights";  // trainer -> agents
inline constexpr const char* kExperienceTopic = "tacc_experience";         // agents -> trainer
// Channel -> agent `node`, one topic per node ("tacc_downlink_<node>"), frame profiles.
std::string downlink_topic(int node);

// Node `node`'s samples on the topics the nodes share (uplink, heartbeat, experience) are
// published in its own partition; the channel and the trainer read every node's partitions. With
// DDS Security the permissions let only node j's identity publish in node_partition(j), and the
// readers take a node's samples only from a writer in its partition (DdsParticipant).
std::string node_partition(int node);  // "tacc_node_<node>"
std::string node_partitions();         // a partition pattern matching every node's partition

// Who writes each topic; the other side reads it. What a node writes is published in its own
// partition, what the channel writes in the default one. The DDS Security permissions of a run
// (agent/dds/security.hpp) are made from this table and nothing else: a topic added or renamed
// here is granted there.
enum class TopicSide { kChannel, kNode };  // the channel (or the trainer hosting it), a tacc_agent
struct TopicRoute {
  std::string (*name)(int node);  // the topic's name (for `node` when it is per node)
  bool per_node;                  // one topic per node, or one shared by all (keyed by node)
  TopicSide writer;               // written by this side only; read by the other
};
const std::vector<TopicRoute>& topic_routes();

// Endpoint QoS profiles (launch/dds/tacc_qos.xml) and the participant profile every profiles
// file must define (launch/dds/tacc_profiles.xml).
inline constexpr const char* kParticipantProfile = "tacc_participant";
inline constexpr const char* kFrameWriterProfile = "tacc_frame_writer";  // Uplink, Downlink
inline constexpr const char* kFrameReaderProfile = "tacc_frame_reader";
inline constexpr const char* kStateWriterProfile = "tacc_state_writer";  // control, heartbeat
inline constexpr const char* kStateReaderProfile = "tacc_state_reader";
inline constexpr const char* kWeightsWriterProfile = "tacc_weights_writer";
inline constexpr const char* kWeightsReaderProfile = "tacc_weights_reader";
inline constexpr const char* kExperienceWriterProfile = "tacc_experience_writer";
inline constexpr const char* kExperienceReaderProfile = "tacc_experience_reader";

// EpisodeControl::command.
inline constexpr uint8_t kCommandStart = dds::COMMAND_START;
inline constexpr uint8_t kCommandStop = dds::COMMAND_STOP;
inline constexpr uint8_t kCommandShutdown = dds::COMMAND_SHUTDOWN;  // agents serving many exit
// Heartbeat::state.
inline constexpr uint8_t kHeartbeatConnected = dds::HEARTBEAT_CONNECTED;
inline constexpr uint8_t kHeartbeatReady = dds::HEARTBEAT_READY;  // set up for Heartbeat::episode
// Experience::kind.
inline constexpr uint8_t kExperienceDecision = dds::EXPERIENCE_DECISION;
inline constexpr uint8_t kExperienceEpisodeEnd = dds::EXPERIENCE_EPISODE_END;

// Bounds of the wire types.
inline constexpr size_t kMaxWireMessageBytes = dds::MAX_MESSAGE_BYTES;  // a frame, a message
inline constexpr size_t kMaxDeliveriesPerFrame = dds::MAX_DELIVERIES;   // per node and frame
inline constexpr size_t kMaxBundleTasks = dds::MAX_BUNDLE_TASKS;        // Uplink bundle, path
inline constexpr size_t kMaxDigestChars = dds::MAX_DIGEST_CHARS;        // scenario digests
inline constexpr size_t kMaxPolicyBytes = dds::MAX_POLICY_BYTES;        // PolicyWeights::policy
inline constexpr size_t kMaxObservationFeatures = dds::MAX_OBSERVATION_FEATURES;
inline constexpr size_t kMaxLookaheadRounds = dds::MAX_LOOKAHEAD_ROUNDS;  // Uplink idle_round_ends

namespace contract_checks {

template <typename T>
using Field = std::remove_cv_t<std::remove_reference_t<T>>;

// The IDL bounds its digest strings by the number (string<64>, see there why): the same one.
static_assert(Field<decltype(std::declval<dds::EpisodeControl>().scenario_digest())>::max_size ==
              kMaxDigestChars);
static_assert(Field<decltype(std::declval<dds::Heartbeat>().scenario_digest())>::max_size ==
              kMaxDigestChars);
// scenario_digest(): 16 hex digits of FNV-1a 64.
static_assert(kMaxDigestChars >= 16);
// The codes fit the octet fields they go into.
static_assert(
    std::is_same_v<Field<decltype(std::declval<dds::EpisodeControl>().command())>, uint8_t>);
static_assert(std::is_same_v<Field<decltype(std::declval<dds::Heartbeat>().state())>, uint8_t>);
static_assert(std::is_same_v<Field<decltype(std::declval<dds::Experience>().kind())>, uint8_t>);
// Node ids and task ids travel as unsigned short; a bundle or path holds every task at most once.
static_assert(kMaxAgents - 1 <= std::numeric_limits<uint16_t>::max());
static_assert(kMaxTasks - 1 <= std::numeric_limits<uint16_t>::max());
static_assert(kMaxBundleTasks >= static_cast<size_t>(kMaxTasks));
static_assert(
    std::is_same_v<Field<decltype(std::declval<dds::Uplink>().bundle())>::value_type, uint16_t>);
// An Experience sample carries a whole observation.
static_assert(kMaxObservationFeatures >= static_cast<size_t>(kObservationSize));
// The deliveries' offsets index the payload.
static_assert(kMaxWireMessageBytes <= std::numeric_limits<uint32_t>::max());

}  // namespace contract_checks

}  // namespace tacc::agent
