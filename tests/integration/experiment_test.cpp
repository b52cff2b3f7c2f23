// tacc_experiment end to end at its smoke budget: every step runs as a real process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "process_util.hpp"

namespace {

namespace fs = std::filesystem;
using tacc::testing::read_file;
using tacc::testing::run_command;

TEST(Experiment, SmokeRunWritesTheComparisonForEveryMethodAndTheReferences) {
  const fs::path dir =
      fs::temp_directory_path() / ("tacc_experiment_test_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const std::string sar = std::string(TACC_SOURCE_DIR) + "/launch/scenarios/sar_10uav_20tasks.json";
  auto r = run_command(std::string(TACC_BIN_DIR) +
                       "/tacc_experiment --smoke --methods mocpo,a2po,mocpo-padding --scenario " +
                       sar + " --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::stringstream csv(read_file(dir / "comparison.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("method,conflict_ratio_mean,", 0), 0u) << line;
  std::vector<std::string> methods;
  while (std::getline(csv, line)) methods.push_back(line.substr(0, line.find(',')));
  EXPECT_EQ(methods,
            (std::vector<std::string>{"acbba", "event", "mocpo", "mocpo-sampled", "a2po",
                                      "a2po-sampled", "mocpo-padding", "mocpo-padding-sampled"}));
  const std::string md = read_file(dir / "comparison.md");
  EXPECT_NE(md.find("| mocpo | "), std::string::npos) << md;
  EXPECT_NE(md.find("-28.1% / -81.4% / -84.6%"), std::string::npos) << md;  // the paper's MOCPO
  EXPECT_NE(read_file(dir / "comparison.json").find("\"method\": \"a2po\""), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "train" / "a2po" / "policy.pb"));
  EXPECT_TRUE(fs::exists(dir / "eval" / "event" / "summary.json"));
  EXPECT_TRUE(fs::exists(dir / "curves.gp"));
  if (run_command("command -v gnuplot").exit_code == 0) {
    EXPECT_TRUE(fs::exists(dir / "curves.png"));
  }
  // A method it does not know is refused before anything runs.
  auto bad =
      run_command(std::string(TACC_BIN_DIR) + "/tacc_experiment --methods mocpo,ppo --scenario " +
                  sar + " --out " + (dir / "bad").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("unknown method 'ppo'"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad" / "train"));
  fs::remove_all(dir);
}

}  // namespace
