#include "channel_emulator/engine/run_scenario.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::channel {
namespace {

const std::string kSar = std::string(TACC_SOURCE_DIR) + "/launch/scenarios/sar_10uav_20tasks.json";

TEST(RunScenario, ResolvesWithTheRunsSeedOrTheFilesOwn) {
  auto own = load_run_scenario(kSar, std::nullopt);
  ASSERT_TRUE(own) << own.error().message;
  EXPECT_EQ(own->seed, 1u);
  EXPECT_EQ(own->scenario.name, "sar_10uav_20tasks");
  EXPECT_EQ(own->scenario.num_agents(), 10);
  auto given = load_run_scenario(kSar, 7);
  ASSERT_TRUE(given);
  EXPECT_EQ(given->seed, 7u);
  auto file = agent::load_scenario_file(kSar);
  ASSERT_TRUE(file);
  auto direct = agent::resolve_scenario(*file, 7);
  ASSERT_TRUE(direct);
  EXPECT_EQ(agent::to_proto(given->scenario).SerializeAsString(),
            agent::to_proto(*direct).SerializeAsString());
}

TEST(RunScenario, ErrorsNameTheFile) {
  auto missing = load_run_scenario("/nonexistent.json", std::nullopt);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, Code::kNotFound);
  EXPECT_EQ(missing.error().message, "/nonexistent.json: cannot open scenario file");

  auto file = agent::load_scenario_file(kSar);
  ASSERT_TRUE(file);
  file->mutable_agents(2)->set_speed_mps(-3);
  const std::filesystem::path bad = std::filesystem::temp_directory_path() /
                                    ("tacc_run_scenario_" + std::to_string(::getpid()) + ".json");
  std::ofstream(bad) << agent::to_json(*file);
  auto invalid = load_run_scenario(bad.string(), 4);
  std::filesystem::remove(bad);
  ASSERT_FALSE(invalid);
  EXPECT_EQ(invalid.error().code, Code::kInvalidArgument);
  EXPECT_EQ(invalid.error().message.rfind(bad.string() + ": invalid scenario:\n", 0), 0u);
  EXPECT_NE(invalid.error().message.find("agents[2].speed_mps: must be > 0, got -3"),
            std::string::npos)
      << invalid.error().message;
}

}  // namespace
}  // namespace tacc::channel
