// tacc_experiment end to end at its smoke budget: every step runs as a real process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "agent/gate/gate_policy.hpp"
#include "process_util.hpp"

namespace {

namespace fs = std::filesystem;
using tacc::testing::read_file;
using tacc::testing::run_command;

TEST(Experiment, SmokeRunWritesTheComparisonForEveryMethodAndTheReferences) {
  const fs::path dir =
      fs::temp_directory_path() / ("tacc_experiment_test_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const std::string sar = tacc::testing::kSar;
  auto r = run_command({tacc::testing::kBin + "/tacc_experiment", "--smoke", "--methods",
                        "mocpo,a2po,mocpo-padding", "--scenario", sar, "--out", dir.string(),
                        "--actor-hidden", "12", "--clip", "0.15", "--epochs", "2"});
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
  // Each policy says what made it, the experiment included.
  auto policy = tacc::agent::GatePolicy::load((dir / "train" / "a2po" / "policy.pb").string());
  ASSERT_TRUE(policy.ok()) << policy.error().message;
  EXPECT_EQ(policy->provenance().tool(), "tacc_trainer");
  // The learning flags reached every trainer, which recorded them.
  EXPECT_EQ(policy->learning().actor_hidden(), 12u);
  EXPECT_EQ(policy->learning().clip(), 0.15);
  EXPECT_EQ(policy->learning().epochs(), 2u);
  auto mocpo = tacc::agent::GatePolicy::load((dir / "train" / "mocpo" / "policy.pb").string());
  ASSERT_TRUE(mocpo.ok()) << mocpo.error().message;
  EXPECT_EQ(mocpo->learning().actor_hidden(), 12u);
  ASSERT_EQ(policy->provenance().launched_by_size(), 1);
  EXPECT_NE(policy->provenance().launched_by(0).find("/tacc_experiment --smoke "),
            std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "eval" / "event" / "summary.json"));
  EXPECT_TRUE(fs::exists(dir / "curves.gp"));
  {  // gnuplot-nox is a bootstrap package: the pictures must be there
    EXPECT_TRUE(fs::exists(dir / "curves.png"));
  }
  // A method it does not know is refused before anything runs.
  auto bad = run_command({tacc::testing::kBin + "/tacc_experiment", "--methods", "mocpo,ppo",
                          "--scenario", sar, "--out", (dir / "bad").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("unknown method 'ppo'"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad" / "train"));
  fs::remove_all(dir);
}

// Checkpoint selection: every K iterations the greedy policy is scored on the selection seeds and
// best_policy.pb keeps the best (within the cost limit, the highest episode reward).
TEST(Experiment, TrainerKeepsTheBestPolicyOfItsSelectionRounds) {
  const fs::path dir =
      fs::temp_directory_path() / ("tacc_selection_test_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const std::string sar = tacc::testing::kSar;
  auto r =
      run_command({tacc::testing::kBin + "/tacc_trainer", "--quiet", "--scenario", sar,
                   "--iterations", "40", "--select-every", "10", "--select-seeds", "900001-900004",
                   "--reward", "conflicts", "--cost-limit-bytes", "40", "--out", dir.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::stringstream csv(read_file(dir / "selection.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line,
            "iteration,episode_reward,convergence_frame,bytes_per_decision,within_limit,best,"
            "converged_share,transmit_share,qualifies");
  int rows = 0, best_rows = 0;
  double best_reward = -1e300, best_seen = -1e300;
  while (std::getline(csv, line)) {
    ++rows;
    std::stringstream f(line);
    std::vector<std::string> c;
    for (std::string cell; std::getline(f, cell, ',');) c.push_back(cell);
    ASSERT_EQ(c.size(), 9u) << line;
    const double reward = std::stod(c[1]);
    if (c[4] == "1" && c[8] == "1") best_seen = std::max(best_seen, reward);
    if (c[5] == "1") {
      ++best_rows;
      best_reward = reward;
    }
  }
  EXPECT_EQ(rows, 4);
  EXPECT_GE(best_rows, 1);
  EXPECT_EQ(best_reward, best_seen);  // the kept one is the best that qualifies within the limit
  auto e = run_command({tacc::testing::kBin + "/tacc_eval", "--scenario", sar, "--gate",
                        "policy:" + (dir / "best_policy.pb").string(), "--greedy", "--seeds", "1-2",
                        "--out", (dir / "eval").string()});
  EXPECT_EQ(e.exit_code, 0) << e.output;
  auto bad = run_command({tacc::testing::kBin + "/tacc_trainer", "--scenario", sar,
                          "--select-seeds", "9-1", "--out", (dir / "bad").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--select-seeds"), std::string::npos) << bad.output;
  fs::remove_all(dir);
}

}  // namespace
