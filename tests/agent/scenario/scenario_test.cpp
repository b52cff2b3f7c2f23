#include "agent/scenario/scenario.hpp"

#include <gtest/gtest.h>

#include "agent/scenario/scenario_generator.hpp"

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::agent {
namespace {

const std::string kScenarios = std::string(TACC_SOURCE_DIR) + "/launch/scenarios/";

constexpr const char* kMinimal = R"({
  "map": {"side_m": 1000},
  "agents": [
    {"start": {"fixed": {"x": 10, "y": 10}}, "speed_mps": 5, "capacity": 2},
    {"start": {"region": {"min": {"x": 0, "y": 0}, "max": {"x": 1000, "y": 100}}},
     "speed_mps": 5, "capacity": 2}
  ],
  "tasks": [
    {"position": {"fixed": {"x": 500, "y": 500}}, "service_time_s": 3, "deadline_s": 100},
    {"position": {"region": {"min": {"x": 0, "y": 500}, "max": {"x": 1000, "y": 1000}}}}
  ],
  "discount": 0.99,
  "episode_frames": 50,
  "seed": 7
})";

TEST(Scenario, ShippedScenariosResolve) {
  for (const char* name : {"sar_10uav_20tasks.json", "swarm_30uav.json"}) {
    auto file = load_scenario_file(kScenarios + name);
    ASSERT_TRUE(file.ok()) << file.error().message;
    auto r = resolve_scenario(*file, 1);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_GT(r->num_tasks(), 0);
  }
  auto sar = resolve_scenario(*load_scenario_file(kScenarios + "sar_10uav_20tasks.json"), 1);
  EXPECT_EQ(sar->num_agents(), 10);
  EXPECT_EQ(sar->num_tasks(), 20);
  EXPECT_EQ(sar->side_m, 4000.0);
}

TEST(Scenario, DefaultsAreTableI) {
  auto r = resolve_scenario(*parse_scenario_json(kMinimal), 7);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->channel.slots_per_frame, 64);
  EXPECT_EQ(r->channel.slot_duration_us, 345.0);
  EXPECT_EQ(r->channel.mtu_bits, 1000);
  EXPECT_NEAR(r->channel.frame_duration_s(), 0.02208, 1e-12);
  EXPECT_EQ(r->tasks[1].base_reward, 1.0);
  EXPECT_EQ(r->tasks[1].distance_scale_m, 1000.0);
  EXPECT_EQ(*r->tasks[0].deadline_s, 100.0);
  EXPECT_FALSE(r->tasks[1].deadline_s.has_value());
}

TEST(Scenario, RegionsAreDrawnPerSeedAndFixedPositionsStay) {
  auto file = *parse_scenario_json(kMinimal);
  auto a = *resolve_scenario(file, 1);
  auto a2 = *resolve_scenario(file, 1);
  auto b = *resolve_scenario(file, 2);
  EXPECT_EQ(a.agents[1].start.x, a2.agents[1].start.x);
  EXPECT_NE(a.agents[1].start.x, b.agents[1].start.x);
  EXPECT_EQ(a.agents[0].start.x, b.agents[0].start.x);
  EXPECT_GE(a.agents[1].start.y, 0.0);
  EXPECT_LE(a.agents[1].start.y, 100.0);
  EXPECT_GE(a.tasks[1].position.y, 500.0);
}

TEST(Scenario, ResolvedScenarioRoundTripsThroughJson) {
  auto a = *resolve_scenario(*parse_scenario_json(kMinimal), 3);
  auto again = parse_scenario_json(to_json(to_proto(a)));
  ASSERT_TRUE(again.ok()) << again.error().message;
  auto b =
      *resolve_scenario(*again, 99);  // every position is fixed now: the seed no longer matters
  EXPECT_EQ(b.agents[1].start.x, a.agents[1].start.x);
  EXPECT_EQ(b.tasks[1].position.y, a.tasks[1].position.y);
  EXPECT_EQ(b.seed, 99u);
}

TEST(Scenario, RewardDistanceIsPathByDefaultStartOnRequestAndRoundTrips) {
  auto dflt = *resolve_scenario(*parse_scenario_json(kMinimal), 3);
  EXPECT_EQ(dflt.distance_reading, DistanceReading::kPath);
  EXPECT_EQ(to_proto(dflt).reward().distance(), "path");
  std::string json = kMinimal;
  json.replace(json.find("\"discount\""), 0, "\"reward\": {\"distance\": \"start\"}, ");
  auto start = resolve_scenario(*parse_scenario_json(json), 3);
  ASSERT_TRUE(start.ok()) << start.error().message;
  EXPECT_EQ(start->distance_reading, DistanceReading::kStart);
  auto again = resolve_scenario(*parse_scenario_json(to_json(to_proto(*start))), 3);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->distance_reading, DistanceReading::kStart);
}

std::string errors_of(const std::string& json) {
  auto parsed = parse_scenario_json(json);
  if (!parsed) return parsed.error().message;
  auto st = validate_scenario(*parsed);
  return st ? "" : st.message();
}

std::string with(const std::string& from, const std::string& to) {
  std::string s = kMinimal;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(Scenario, ErrorsNameTheFieldAndTheValue) {
  EXPECT_EQ(errors_of(kMinimal), "");
  EXPECT_EQ(errors_of(with("\"speed_mps\": 5, \"capacity\": 2}\n  ]",
                           "\"speed_mps\": -3, \"capacity\": 2}\n  ]")),
            "agents[1].speed_mps: must be > 0, got -3");
  EXPECT_EQ(errors_of(with("\"x\": 500, \"y\": 500", "\"x\": 1500, \"y\": 500")),
            "tasks[0].position.fixed.x: must be within the map [0, 1000], got 1500");
  EXPECT_EQ(errors_of(with("\"discount\": 0.99", "\"discount\": 1.5")),
            "discount: must be in (0, 1], got 1.5");
  EXPECT_EQ(errors_of(with("\"discount\": 0.99",
                           "\"reward\": {\"distance\": \"tour\"}, \"discount\": 0.99")),
            "reward.distance: must be path or start, got 'tour'");
  EXPECT_EQ(errors_of(with("\"deadline_s\": 100", "\"deadline_s\": 0")),
            "tasks[0].deadline_s: must be > 0, got 0");
  EXPECT_EQ(errors_of(with("\"episode_frames\": 50", "\"episode_frames\": 0")),
            "episode_frames: must be in [1, 1000000], got 0");
  EXPECT_EQ(errors_of(with("\"capacity\": 2}\n  ],", "\"capacity\": 0}\n  ],")),
            "agents[1].capacity: must be in [1, 16], got 0");
  EXPECT_EQ(errors_of(with("{\"start\": {\"fixed\"", "{\"id\": 4, \"start\": {\"fixed\"")),
            "agents[0].id: must be 0 (ids are dense, in file order), got 4");
  EXPECT_EQ(
      errors_of(with("\"max\": {\"x\": 1000, \"y\": 100}", "\"max\": {\"x\": 1000, \"y\": -1}")),
      "agents[1].start.region.max.y: must be within the map [0, 1000], got -1\n"
      "agents[1].start.region: min must not exceed max");
  EXPECT_NE(errors_of(with("\"discount\"", "\"discont\"")).find("discont"), std::string::npos);
  EXPECT_NE(errors_of("{not json").find("invalid scenario JSON"), std::string::npos);
  EXPECT_NE(errors_of(R"({"map": {"side_m": 10}, "discount": 1, "episode_frames": 1})")
                .find("agents: must list at least one agent"),
            std::string::npos);
}

// Issue 11: a base_reward of 1e308 passed validation; every bid then overflowed the wire's 32-bit
// floats and every node was dropped for a non-finite bid.
TEST(Scenario, BaseRewardIsBoundedByWhatABidCanCarry) {
  const std::string reward = "\"service_time_s\": 3, \"deadline_s\": 100";
  auto with_reward = [&](const std::string& r) {
    return with(reward, reward + ", \"reward\": {\"base_reward\": " + r + "}");
  };
  EXPECT_EQ(errors_of(with_reward("1e308")),
            "tasks[0].reward.base_reward: must be at most 1e+30 (bids travel as 32-bit floats), "
            "got 1e+308");
  EXPECT_EQ(errors_of(with_reward("1e30")), "");
  EXPECT_EQ(errors_of(with_reward("0")), "tasks[0].reward.base_reward: must be > 0, got 0");
}

TEST(Scenario, MissingFileIsNamed) {
  auto r = load_scenario_file("/nonexistent/x.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "/nonexistent/x.json: cannot open scenario file");
}

TEST(ScenarioGenerator, GeneratesValidScenariosOfTheRequestedShape) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    GeneratorOptions g;
    g.num_agents = 7;
    g.num_tasks = 13;
    g.seed = seed;
    g.deadline_fraction = 0.3;
    auto s = generate_scenario(g);
    ASSERT_TRUE(validate_scenario(s).ok()) << validate_scenario(s).message();
    EXPECT_EQ(s.agents_size(), 7);
    EXPECT_EQ(s.tasks_size(), 13);
  }
  GeneratorOptions g;
  EXPECT_EQ(generate_scenario(g).SerializeAsString(), generate_scenario(g).SerializeAsString());
}

}  // namespace
}  // namespace tacc::agent
