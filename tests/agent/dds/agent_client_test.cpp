// What AgentClient::run() refuses before it touches DDS (or where DDS cannot be set up), with
// the codes that make tacc_agent's documented exit codes.
#include "agent/dds/agent_client.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "agent/scenario/scenario.hpp"

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::agent {
namespace {

namespace fs = std::filesystem;

const std::string kSar = std::string(TACC_SOURCE_DIR) + "/launch/scenarios/sar_10uav_20tasks.json";

AgentClientOptions options_for(const std::string& scenario, int node) {
  AgentClientOptions o;
  o.scenario_path = scenario;
  o.node = node;
  o.timeout_s = 0.1;
  return o;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(AgentClient, RefusesANodeTheScenarioDoesNotHave) {
  auto st = AgentClient(options_for(kSar, 12), nullptr).run();
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, Code::kInvalidArgument);
  EXPECT_EQ(st.message(), "--node 12: the scenario has 10 agents");
  EXPECT_EQ(exit_code(st.error()), 2);
}

TEST(AgentClient, RefusesAScenarioThatIsNotThereOrInvalid) {
  auto missing = AgentClient(options_for("/nonexistent.json", 0), nullptr).run();
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, Code::kNotFound);
  EXPECT_TRUE(has(missing.message(), "cannot open scenario file")) << missing.message();
  EXPECT_EQ(exit_code(missing.error()), 2);

  auto file = load_scenario_file(kSar);
  ASSERT_TRUE(file);
  file->mutable_agents(0)->set_speed_mps(-3);
  const fs::path bad =
      fs::temp_directory_path() / ("tacc_agent_client_bad_" + std::to_string(::getpid()) + ".json");
  std::ofstream(bad) << to_json(*file);
  auto invalid = AgentClient(options_for(bad.string(), 0), nullptr).run();
  fs::remove(bad);
  ASSERT_FALSE(invalid);
  EXPECT_EQ(invalid.error().code, Code::kInvalidArgument);
  EXPECT_TRUE(has(invalid.message(), bad.string() + ": invalid scenario:\n")) << invalid.message();
  EXPECT_TRUE(has(invalid.message(), "agents[0].speed_mps")) << invalid.message();
}

TEST(AgentClient, RefusesExperienceWithoutAPolicyGate) {
  AgentClientOptions o = options_for(kSar, 0);
  o.experience = true;
  auto st = AgentClient(o, nullptr).run();
  ASSERT_FALSE(st);
  EXPECT_EQ(st.message(), "--experience needs a policy gate");
}

TEST(AgentClient, AProfileFileThatIsNotThereIsADdsFailure) {
  AgentClientOptions o = options_for(kSar, 1);
  o.profile = "/nonexistent.xml";
  auto st = AgentClient(o, nullptr).run();
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, Code::kUnavailable);
  EXPECT_TRUE(has(st.message(), "/nonexistent.xml not found")) << st.message();
  EXPECT_EQ(exit_code(st.error()), 1);
}

}  // namespace
}  // namespace tacc::agent
