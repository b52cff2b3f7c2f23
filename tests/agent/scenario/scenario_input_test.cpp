// Scenario files as untrusted input (issue 11): a size limit (so /dev/zero is refused after a few
// MiB), duplicate keys refused naming the key, bounded map sizes, and 1200 seeded mutations of
// the shipped scenarios each parsed and validated or refused as bad input, never a crash.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <string>

#include "agent/scenario/scenario.hpp"
#include "agent/scenario/scenario_generator.hpp"
#include "tests/fuzz/mutations.hpp"

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::agent {
namespace {

std::string shipped(const std::string& name) {
  std::ifstream in(std::string(TACC_SOURCE_DIR) + "/launch/scenarios/" + name, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(ScenarioInput, DevZeroIsRefusedAtTheSizeLimitWithBoundedMemory) {
  const long before = tacc::testing::peak_rss_mib();
  auto r = load_scenario_file("/dev/zero");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Code::kInvalidArgument);
  EXPECT_EQ(exit_code(r.error()), 2);
  EXPECT_EQ(r.error().message, "/dev/zero: scenario file larger than the limit of 4194304 bytes");
  EXPECT_LT(tacc::testing::peak_rss_mib() - before, 64);
  auto big = parse_scenario_json(std::string(kMaxScenarioFileBytes + 1, ' '));
  ASSERT_FALSE(big);
  EXPECT_NE(big.error().message.find("larger than the limit"), std::string::npos);
}

TEST(ScenarioInput, ADuplicateKeyIsRefusedNamingItAndWhereItIs) {
  const std::string base =
      R"({"map": {"side_m": 1000}, "agents": [{"start": {"fixed": {"x": 1, "y": 1}}, "speed_mps": 10, "capacity": 1}], "episode_frames": 10, "discount": 1})";
  ASSERT_TRUE(parse_scenario_json(base));
  for (const auto& [json, what] : std::vector<std::pair<std::string, std::string>>{
           {R"({"name": "a", "name": "b"})", "duplicate key 'name' in the top level"},
           {R"({"map": {"side_m": 1000, "sideM": 2000}})",
            "duplicate key 'sideM' in map (also given as 'side_m')"},
           {R"({"agents": [{}, {"speed_mps": 1, "speed_mps": 2}]})",
            "duplicate key 'speed_mps' in agents[1]"},
           {R"({"agents": [{"start": {"fixed": {"x": 1, "x": 2}}}]})",
            "duplicate key 'x' in agents[0].start.fixed"},
           {R"({"episode_frames": 10, "episodeFrames": 10})",
            "duplicate key 'episodeFrames' in the top level (also given as 'episode_frames')"},
           {R"({"tasks": [], "tasks": []})", "duplicate key 'tasks' in the top level"}}) {
    auto r = parse_scenario_json(json);
    ASSERT_FALSE(r) << json;
    EXPECT_EQ(r.error().code, Code::kInvalidArgument);
    EXPECT_EQ(r.error().message, "invalid scenario JSON: " + what);
  }
  // Equal keys in different objects are not duplicates; a key inside a string is no key.
  EXPECT_TRUE(parse_scenario_json(
      R"({"name": "x\"name\": 1", "agents": [{"speed_mps": 1}, {"speed_mps": 2}]})"));
}

TEST(ScenarioInput, MapSizesAreBounded) {
  idl::Scenario s;
  auto file =
      load_scenario_file(std::string(TACC_SOURCE_DIR) + "/launch/scenarios/sar_10uav_20tasks.json");
  ASSERT_TRUE(file) << file.error().message;
  s = *file;
  for (int i = 0; i <= kMaxObstacles; ++i) {
    auto* p = s.mutable_map()->add_obstacles();
    for (int v = 0; v < 3; ++v) {
      auto* x = p->add_vertices();
      x->set_x(v);
      x->set_y(v * v);
    }
  }
  auto* many = s.mutable_map()->mutable_obstacles(0);
  for (int v = 0; v < kMaxPolygonVertices; ++v) *many->add_vertices() = many->vertices(0);
  for (int i = 0; i <= kMaxInterferenceZones; ++i) {
    auto* z = s.mutable_map()->add_interference_zones();
    z->set_radius_m(1);
  }
  s.set_name(std::string(kMaxNameBytes + 1, 'n'));
  auto st = validate_scenario(s);
  ASSERT_FALSE(st);
  for (const char* what : {"map.obstacles: at most 256 obstacles, got",
                           "map.obstacles[0].vertices: must have 3 to 256",
                           "map.interference_zones: at most 256 zones", "name: at most 1024 bytes"})
    EXPECT_NE(st.error().message.find(what), std::string::npos) << st.error().message;
}

// The issue: 4096 agents passed validation, and tacc_allocate then reached 5 GB after 120 s. The
// limits are now the largest sizes measured to run (parameters.hpp).
TEST(ScenarioInput, ScenariosBeyondTheMeasuredLimitsAreRefused) {
  auto errors = [](int n, int m, int capacity) {
    GeneratorOptions g;
    g.num_agents = n;
    g.num_tasks = m;
    g.capacity = capacity;
    auto st = validate_scenario(generate_scenario(g));
    return st ? std::string() : st.error().message;
  };
  EXPECT_EQ(errors(4096, 20, 1), "agents: at most 256 agents, got 4096");
  EXPECT_EQ(errors(10, 1025, 1), "tasks: at most 1024 tasks, got 1025");
  EXPECT_NE(errors(10, 20, 17).find("agents[0].capacity: must be in [1, 16], got 17"),
            std::string::npos);
  EXPECT_EQ(errors(256, 1024, 16), "");  // the worst case: measured 43 s CPU, 0.77 GB
}

// 600 seeded mutations of each shipped scenario: bit flips, truncations, huge and negative
// numbers, values of the wrong type, renamed and repeated keys. Each either parses, validates and
// resolves, or is refused as bad input with a message; nothing crashes; memory stays bounded.
TEST(ScenarioInput, MutatedScenariosResolveOrAreRefused) {
  const long before = tacc::testing::peak_rss_mib();
  int refused = 0, resolved = 0;
  for (const char* name : {"sar_10uav_20tasks.json", "swarm_30uav.json"}) {
    const std::string good = shipped(name);
    ASSERT_FALSE(good.empty()) << name;
    std::mt19937_64 rng(21);
    for (int i = 0; i < 600; ++i) {
      const std::string bad = tacc::testing::mutate_json(good, rng);
      auto parsed = parse_scenario_json(bad);
      if (!parsed) {
        ++refused;
        EXPECT_EQ(parsed.error().code, Code::kInvalidArgument);
        EXPECT_FALSE(parsed.error().message.empty());
        continue;
      }
      auto r = resolve_scenario(*parsed, 1);
      if (!r) {
        ++refused;
        EXPECT_EQ(r.error().code, Code::kInvalidArgument);
        EXPECT_FALSE(r.error().message.empty());
        continue;
      }
      ++resolved;
      EXPECT_LE(r->num_agents(), kMaxAgents);
      EXPECT_LE(r->num_tasks(), kMaxTasks);
    }
  }
  EXPECT_GT(refused, 600);
  EXPECT_GT(resolved, 50);
  EXPECT_LT(tacc::testing::peak_rss_mib() - before, 256);
  std::cout << "mutated scenarios: " << refused << " refused, " << resolved << " resolved\n";
}

}  // namespace
}  // namespace tacc::agent
