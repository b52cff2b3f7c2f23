// The scenario's scalar parameters, each declared once: its field path in the scenario file, its
// default, the rule it is validated with, its unit and what it means (ns-3's AddAttribute, as a
// constexpr table). The resolved structs of scenario.hpp take their defaults from this table;
// validate_scenario(), resolve_scenario() and to_proto() walk it; the README's table of channel and
// node parameters is parameters_markdown() (a test checks that the two agree).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <variant>

namespace tacc::agent {

enum class Param {
  kSlotsPerFrame,
  kSlotDurationUs,
  kMtuBits,
  kQueueCapacity,
  kRangeM,
  kPathLossExponent,
  kShadowingSigmaDb,
  kObstacleLossDb,
  kTxPowerDbm,
  kReferenceLossDb,
  kNoiseFloorDbm,
  kOutagePGoodToBad,
  kOutagePBadToGood,
  kOutageBadLoss,
  kComputeFramesMin,
  kComputeFramesMax,
  kRefreshRounds,
  kFloorRounds,
  kCount,
};

enum class Rule {
  kIntRange,     // an integer in [min, max]
  kAtMost,       // an integer in [0, max]
  kPositive,     // finite, > 0
  kNonNegative,  // finite, >= 0
  kFinite,
  kProbability,  // in [0, 1]
  kCustom,       // checked by validate_scenario() against another field (compute_frames_max)
};

struct ParameterSpec {
  Param id;
  std::string_view path;  // field path in the scenario file: "channel.outage.bad_loss"
  double default_value;   // exact for the integer parameters
  Rule rule;
  double min;  // kIntRange
  double max;  // kIntRange, kAtMost
  std::string_view unit;
  std::string_view doc;
};

// In the order they are validated and documented; kParameters[i].id == Param(i).
inline constexpr ParameterSpec kParameters[] = {
    {Param::kSlotsPerFrame, "channel.slots_per_frame", 64, Rule::kIntRange, 1, 65535, "slots",
     "TDMA slots per frame (Table I). DDS process nodes: at most 256 (a Downlink holds one "
     "delivery per slot)"},
    {Param::kSlotDurationUs, "channel.slot_duration_us", 345, Rule::kPositive, 0, 0, "us",
     "slot length (Table I); a frame is slots_per_frame x slot_duration_us"},
    {Param::kMtuBits, "channel.mtu_bits", 1000, Rule::kIntRange, 8, 1'000'000, "bits",
     "bits per slot (Table I); a message of B bits takes ceil(B / mtu_bits) slots of one frame"},
    {Param::kQueueCapacity, "channel.queue_capacity", 4, Rule::kIntRange, 1, 1024, "messages",
     "TDMA queue per agent (drop-tail)"},
    {Param::kRangeM, "channel.range_m", 5000, Rule::kPositive, 0, 0, "m", "no delivery beyond"},
    {Param::kPathLossExponent, "channel.path_loss_exponent", 2.2, Rule::kPositive, 0, 0, "",
     "log-distance path loss exponent"},
    {Param::kShadowingSigmaDb, "channel.shadowing_sigma_db", 4, Rule::kNonNegative, 0, 0, "dB",
     "log-normal shadowing, one draw per link and episode"},
    {Param::kObstacleLossDb, "channel.obstacle_loss_db", 30, Rule::kNonNegative, 0, 0, "dB",
     "extra loss when the line of sight crosses an obstacle"},
    {Param::kTxPowerDbm, "channel.tx_power_dbm", 20, Rule::kFinite, 0, 0, "dBm", "transmit power"},
    {Param::kReferenceLossDb, "channel.reference_loss_db", 40, Rule::kFinite, 0, 0, "dB",
     "path loss at 1 m"},
    {Param::kNoiseFloorDbm, "channel.noise_floor_dbm", -110, Rule::kFinite, 0, 0, "dBm",
     "receiver noise floor, raised inside interference zones"},
    {Param::kOutagePGoodToBad, "channel.outage.p_good_to_bad", 0.002, Rule::kProbability, 0, 0,
     "per frame", "Gilbert-Elliott outage: probability a good link turns bad"},
    {Param::kOutagePBadToGood, "channel.outage.p_bad_to_good", 0.2, Rule::kProbability, 0, 0,
     "per frame", "Gilbert-Elliott outage: probability a bad link recovers"},
    {Param::kOutageBadLoss, "channel.outage.bad_loss", 1, Rule::kProbability, 0, 0, "",
     "loss probability while a link is bad"},
    {Param::kComputeFramesMin, "nodes.compute_frames_min", 1, Rule::kIntRange, 1, 10000, "frames",
     "shortest computation round, drawn per round from [min, max]"},
    {Param::kComputeFramesMax, "nodes.compute_frames_max", 3, Rule::kCustom, 1, 10000, "frames",
     "longest computation round (>= compute_frames_min)"},
    {Param::kRefreshRounds, "nodes.refresh_rounds", 10, Rule::kAtMost, 0, 1'000'000, "rounds",
     "ACBBA staleness refresh: resend all known after this many rounds without sending; 0 never"},
    {Param::kFloorRounds, "nodes.floor_rounds", 20, Rule::kAtMost, 0, 1'000'000, "rounds",
     "safety floor, for every gate: after this many rounds in a row in which the protocol had "
     "something to send and the gate held it back, the node sends it anyway; 0 off"},
};
inline constexpr int kNumParameters = static_cast<int>(Param::kCount);
static_assert(sizeof(kParameters) / sizeof(kParameters[0]) == kNumParameters);
consteval bool parameters_in_order() {
  for (int i = 0; i < kNumParameters; ++i)
    if (kParameters[i].id != static_cast<Param>(i)) return false;
  return true;
}
static_assert(parameters_in_order(), "kParameters[i].id must be Param(i)");

constexpr const ParameterSpec& parameter(Param p) { return kParameters[static_cast<int>(p)]; }
constexpr double default_of(Param p) { return parameter(p).default_value; }
constexpr int default_int(Param p) { return static_cast<int>(parameter(p).default_value); }

// The sizes a scenario may have: the largest the tools were measured to run in reasonable time and
// memory (tacc_allocate and the in-process frame engine on this project's 2-core machine; the
// figures are in limits_markdown() and the README). Above them the validation refuses the file.
// Ids travel as 16-bit values (0xFFFF = none), far above these.
inline constexpr int kMaxAgents = 256;
inline constexpr int kMaxTasks = 1024;
inline constexpr int kMaxCapacity = 16;  // N_j, tasks in one bundle
inline constexpr int kMaxEpisodeFrames = 1'000'000;
inline constexpr int kMaxObstacles = 256;
inline constexpr int kMaxPolygonVertices = 256;
inline constexpr int kMaxInterferenceZones = 256;
inline constexpr size_t kMaxNameBytes = 1024;
// Largest scenario file, bytes: a scenario at every limit above is about 0.5 MiB of JSON;
// /dev/zero or a stray binary is refused after reading 4 MiB.
inline constexpr size_t kMaxScenarioFileBytes = 4u << 20;

struct ScenarioLimit {
  std::string_view field;
  double max;
  std::string_view why;
};
inline constexpr ScenarioLimit kScenarioLimits[] = {
    {"agents", kMaxAgents,
     "tacc_allocate (ideal medium, ACBBA, 2 tasks per agent, capacity 3): 256 agents 0.43 GB, 6 s "
     "CPU; 512 agents 2.4 GB (memory grows as agents^2 x tasks)"},
    {"tasks", kMaxTasks, "256 agents x 1024 tasks: 0.43 GB, 6 s CPU"},
    {"agents[].capacity", kMaxCapacity,
     "256 agents x 1024 tasks: capacity 8 0.66 GB, 11.5 s CPU; capacity 16 0.77 GB, 43 s CPU (the "
     "worst case the limits admit)"},
    {"episode_frames", kMaxEpisodeFrames,
     "30 virtual nodes run 18,644 frames/s (emulation benchmark): 1,000,000 frames in about a "
     "minute"},
    {"map.obstacles", kMaxObstacles, "every link's line of sight is tested against each edge"},
    {"map.obstacles[].vertices", kMaxPolygonVertices, ""},
    {"map.interference_zones", kMaxInterferenceZones, ""},
    {"name", kMaxNameBytes, "bytes"},
    {"(the file)", kMaxScenarioFileBytes, "bytes; a scenario at every limit is about 0.5 MiB"},
};

// The Markdown table of kScenarioLimits: field, largest value, measured cost.
std::string limits_markdown();

// "must be in [1, 1024], got 0" if `v` breaks `p`'s rule (kCustom never does), else empty.
std::string check_parameter(const ParameterSpec& p, double v);

// The Markdown table of the parameters: path, default, unit, valid values, meaning.
std::string parameters_markdown();

}  // namespace tacc::agent
