// What the tests of tacc_trainer's DDS mode compare: a small swarm to train on, training.csv's
// rows without its clocks, and a run's learner against a reference run's.
#pragma once

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "agent/scenario/scenario.hpp"
#include "tests/integration/process_util.hpp"
#include "trainer/training/checkpoint.hpp"

namespace tacc::testing {

// The SAR scenario cut to 4 UAVs and 8 tasks ("sar_4uav_8tasks"), written to `path`: short runs.
inline void write_small_sar(const std::filesystem::path& path) {
  auto file = agent::load_scenario_file(kSar);
  ASSERT_TRUE(file) << file.error().message;
  file->set_name("sar_4uav_8tasks");
  file->mutable_agents()->DeleteSubrange(4, file->agents_size() - 4);
  file->mutable_tasks()->DeleteSubrange(8, file->tasks_size() - 8);
  std::string json;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(*file, &json).ok());
  std::ofstream(path) << json;
}

// training.csv's rows without the columns that are clocks (wall_s, decisions_per_s).
inline std::vector<std::string> rows_without_clocks(const std::filesystem::path& csv) {
  auto lines = csv_lines(read_file(csv));
  std::vector<std::string> out;
  std::vector<bool> clock;
  for (size_t i = 0; i < lines.size(); ++i) {
    std::stringstream in(lines[i]);
    std::string cell, kept;
    for (size_t c = 0; std::getline(in, cell, ','); ++c) {
      if (i == 0) clock.push_back(cell == "wall_s" || cell == "decisions_per_s");
      if (c >= clock.size() || !clock[c]) kept += cell + ",";
    }
    out.push_back(kept);
  }
  return out;
}

// The learner of the run in `dir` (its checkpoint) is the one of `reference`, weight for weight.
inline void expect_same_learner(const std::filesystem::path& dir,
                                const trainer::Checkpoint& reference) {
  auto c = trainer::Checkpoint::load(dir / "checkpoint.pb");
  ASSERT_TRUE(c) << c.error().message;
  const auto& r = reference.proto();
  EXPECT_EQ(c->proto().policy().actor().SerializeAsString(), r.policy().actor().SerializeAsString())
      << dir;
  EXPECT_EQ(c->proto().policy().normalization().SerializeAsString(),
            r.policy().normalization().SerializeAsString())
      << dir;
  EXPECT_EQ(c->proto().critic().SerializeAsString(), r.critic().SerializeAsString()) << dir;
  EXPECT_EQ(c->proto().penalty().SerializeAsString(), r.penalty().SerializeAsString()) << dir;
  EXPECT_EQ(c->proto().lambda(), r.lambda()) << dir;
}

}  // namespace tacc::testing
