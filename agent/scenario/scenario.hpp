// The resolved scenario: every position fixed for one episode seed, every default filled in.
// Produced from a scenario file (idl/scenario.proto in JSON) by load_scenario_file() +
// resolve_scenario(); this is what the allocation, channel and trainer code consume.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "agent/common/status.hpp"
#include "agent/scenario/parameters.hpp"
#include "idl/scenario.pb.h"

namespace tacc::agent {

struct Vec2 {
  double x = 0.0;  // m
  double y = 0.0;  // m
};

double distance(Vec2 a, Vec2 b);  // m

struct InterferenceZone {
  Vec2 center;
  double radius_m = 0.0;
  double noise_rise_db = 0.0;
};

enum class NodeKind { kProcess, kVirtual, kRemote };
const char* to_string(NodeKind k);

struct AgentSpec {
  int id = 0;  // == index in Scenario::agents
  Vec2 start;
  double speed_mps = 1.0;
  int capacity = 1;  // N_j
  NodeKind node = NodeKind::kProcess;
};

struct TaskSpec {
  int id = 0;  // == index in Scenario::tasks
  Vec2 position;
  double base_reward = 1.0;
  double distance_scale_m = 1000.0;
  double service_time_s = 0.0;
  std::optional<double> deadline_s;
};

// The defaults, ranges and meanings of the parameters below are in parameters.hpp.
struct GilbertElliottParams {
  double p_good_to_bad = default_of(Param::kOutagePGoodToBad);  // per frame
  double p_bad_to_good = default_of(Param::kOutagePBadToGood);  // per frame
  double bad_loss = default_of(Param::kOutageBadLoss);
};

// Table I of the paper, the TDMA queue and the link model (see idl/scenario.proto).
struct ChannelParams {
  int slots_per_frame = default_int(Param::kSlotsPerFrame);
  double slot_duration_us = default_of(Param::kSlotDurationUs);
  int mtu_bits = default_int(Param::kMtuBits);
  int queue_capacity = default_int(Param::kQueueCapacity);  // messages per agent
  double range_m = default_of(Param::kRangeM);
  double tx_power_dbm = default_of(Param::kTxPowerDbm);
  double reference_loss_db = default_of(Param::kReferenceLossDb);
  double path_loss_exponent = default_of(Param::kPathLossExponent);
  double shadowing_sigma_db = default_of(Param::kShadowingSigmaDb);
  double noise_floor_dbm = default_of(Param::kNoiseFloorDbm);
  double obstacle_loss_db = default_of(Param::kObstacleLossDb);
  GilbertElliottParams outage;
  double frame_duration_s() const { return slots_per_frame * slot_duration_us * 1e-6; }
};

struct NodeParams {
  int compute_frames_min = default_int(Param::kComputeFramesMin);
  int compute_frames_max = default_int(Param::kComputeFramesMax);
  int refresh_rounds = default_int(Param::kRefreshRounds);
  int floor_rounds = default_int(Param::kFloorRounds);  // the gates' safety floor (gate.hpp)
};

// How d_k of eq. 23-24 is read (idl/scenario.proto ScoringRule, agent/allocation/scoring.hpp).
enum class DistanceReading {
  kPath,   // the flown tour from the start through the earlier tasks of the path (default)
  kStart,  // the straight line from the start (the reading before issue 10)
};
const char* to_string(DistanceReading d);  // "path" | "start"

struct Scenario {
  std::string name;
  double side_m = 1000.0;
  std::vector<std::vector<Vec2>> obstacles;  // simple polygons
  std::vector<InterferenceZone> interference_zones;
  std::vector<AgentSpec> agents;
  std::vector<TaskSpec> tasks;
  double discount = 1.0;                                      // phi per second, (0, 1]
  DistanceReading distance_reading = DistanceReading::kPath;  // reward.distance
  ChannelParams channel;
  NodeParams nodes;
  int episode_frames = 100;
  uint64_t seed = 0;  // episode seed the positions were drawn with

  int num_agents() const { return static_cast<int>(agents.size()); }
  int num_tasks() const { return static_cast<int>(tasks.size()); }
};

// Largest base_reward: a bid (at most the task's base_reward) travels as a 32-bit float (at most
// 3.4e38); above it every bid overflows to infinity and every node's uplinks are refused
// ("non-finite bid"). Runs were checked up to 1e38; the bound keeps a margin.
inline constexpr double kMaxBaseReward = 1e30;

// Reads a JSON scenario file into the schema message. Errors name the file and the JSON problem: a
// file larger than kMaxScenarioFileBytes, bad JSON, an unknown field, a key given twice.
Result<idl::Scenario> load_scenario_file(const std::string& path);
Result<idl::Scenario> parse_scenario_json(const std::string& json);

// Checks every field; all problems are reported, one per line, each naming the field and value
// ("agents[2].speed_mps: must be > 0, got -3").
Status validate_scenario(const idl::Scenario& scenario);

// Validates, fills defaults and draws region placements from `seed`. Deterministic in (file, seed).
Result<Scenario> resolve_scenario(const idl::Scenario& scenario, uint64_t seed);

// The resolved scenario as a schema message with every position fixed (for DIR/scenario.json);
// resolving it again with any seed gives the same Scenario.
idl::Scenario to_proto(const Scenario& scenario);
std::string to_json(const idl::Scenario& scenario);

}  // namespace tacc::agent
