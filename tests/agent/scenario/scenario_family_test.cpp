#include "agent/scenario/scenario_family.hpp"

#include <gtest/gtest.h>

#include <string>

#include "agent/scenario/scenario.hpp"

namespace tacc::agent {
namespace {

const std::string kShipped = std::string(TACC_SOURCE_DIR) + "/launch/scenarios/family_general.json";

TEST(ScenarioFamily, TheShippedFamilyLoadsAndItsDrawsAreValidScenariosWithinItsRanges) {
  auto f = load_family_file(kShipped);
  ASSERT_TRUE(f.ok()) << f.error().message;
  int smallest = 1000, largest = 0;
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    const idl::Scenario s = sample_family(*f, seed);
    auto resolved = resolve_scenario(s, seed);
    ASSERT_TRUE(resolved.ok()) << "seed " << seed << ": " << resolved.error().message;
    const int n = resolved->num_agents(), m = resolved->num_tasks();
    smallest = std::min(smallest, n);
    largest = std::max(largest, n);
    EXPECT_GE(n, 10);
    EXPECT_LE(n, 60);
    EXPECT_GE(m, n - 1);  // round(n * [1, 3])
    EXPECT_LE(m, 3 * n + 1);
    EXPECT_GE(resolved->side_m, 3500);
    EXPECT_LE(resolved->side_m, 8500);
    EXPECT_LE(resolved->interference_zones.size(), 5u);
    EXPECT_EQ(resolved->episode_frames, 200 + 10 * n);
    EXPECT_GE(resolved->nodes.compute_frames_max, resolved->nodes.compute_frames_min + 1);
    for (const auto& a : resolved->agents) EXPECT_LE(a.start.y, resolved->side_m / 6 + 1e-9);
  }
  EXPECT_LT(smallest, 20);  // the draws spread over the range
  EXPECT_GT(largest, 50);
}

TEST(ScenarioFamily, ADrawIsDeterministicInTheSeedAndDiffersBetweenSeeds) {
  auto f = load_family_file(kShipped);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(sample_family(*f, 7).SerializeAsString(), sample_family(*f, 7).SerializeAsString());
  EXPECT_NE(sample_family(*f, 7).SerializeAsString(), sample_family(*f, 8).SerializeAsString());
}

TEST(ScenarioFamily, BadFamiliesAreRefusedNamingEveryBadField) {
  auto err = [](const std::string& json) {
    auto f = parse_family_json(json);
    EXPECT_FALSE(f.ok()) << json;
    return f.ok() ? std::string() : f.error().message;
  };
  const std::string e = err(R"({"agents": {"min": 30, "max": 80}, "side_m": {"min": 9, "max": 5}})");
  EXPECT_NE(e.find("agents: max 80 must be in [2, 64]"), std::string::npos) << e;
  EXPECT_NE(e.find("side_m: min 9 must be in [500, 50000]"), std::string::npos) << e;
  EXPECT_NE(e.find("side_m: min 9 is above max 5"), std::string::npos) << e;
  // Every range is required (min 0 is below the agents' and the map's bounds).
  EXPECT_NE(err("{}").find("agents: min 0"), std::string::npos);
  EXPECT_NE(err(R"({"agnets": {"min": 2}})").find("invalid family JSON"), std::string::npos);
  EXPECT_NE(err(R"({"name": "a", "name": "b"})").find("duplicate key"), std::string::npos);
  EXPECT_NE(err(std::string(kMaxFamilyFileBytes + 1, ' ')).find("larger than the limit"),
            std::string::npos);
  auto missing = load_family_file("/nonexistent/family.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, Code::kNotFound);
}

}  // namespace
}  // namespace tacc::agent
