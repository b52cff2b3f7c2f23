#include "trainer/training/training_run.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "trainer/training/checkpoint.hpp"

namespace tacc::trainer {
namespace {

namespace fs = std::filesystem;

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A source whose every iteration ends with `error`.
class FailingSource final : public EpisodeSource {
 public:
  explicit FailingSource(Error error) : error_(std::move(error)) {}
  Status run_iteration(const agent::GatePolicy&, int, std::vector<EpisodeOutcome>&) override {
    return error_;
  }

 private:
  Error error_;
};

class TrainingRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tacc_training_run_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    o_.scenario_path = std::string(TACC_SOURCE_DIR) + "/launch/scenarios/sar_10uav_20tasks.json";
    o_.out_dir = dir_;
    o_.iterations = 2;
    o_.episodes_per_iteration = 1;
    o_.cost_limit_bytes = 5;  // far below what the initial policy sends: lambda rises
    o_.reward = RewardKind::kConflicts;
    o_.trained_by = "tacc_trainer --test";
    output_.note = [this](const std::string& s) { notes_ += s + "\n"; };
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result<std::unique_ptr<TrainingRun>> open() { return TrainingRun::open(o_, output_); }

  fs::path dir_;
  TrainingOptions o_;
  TrainingOutput output_;
  std::string notes_;
};

TEST_F(TrainingRunTest, ResumeRestoresLambdaAndItsIntegralAndContinuesTheCurve) {
  auto first = open();
  ASSERT_TRUE(first.ok()) << first.error().message;
  InProcessEpisodes source((*first)->scenario(), o_.seed, o_.threads, o_.reward);
  ASSERT_TRUE((*first)->run(source).ok());
  const double lambda = (*first)->learner().lambda();
  const double integral = (*first)->learner().lambda_integral();
  ASSERT_GT(lambda, 0.0);
  ASSERT_NE(lambda, integral);  // the proportional term is in lambda only

  o_.resume = true;
  o_.cost_limit_bytes = -1;  // the checkpoint's
  notes_.clear();
  auto second = open();
  ASSERT_TRUE(second.ok()) << second.error().message;
  EXPECT_EQ((*second)->start_iteration(), 2);
  EXPECT_EQ((*second)->learner().lambda(), lambda);
  EXPECT_EQ((*second)->learner().lambda_integral(), integral);
  EXPECT_EQ((*second)->cost_limit_kb(), 0.005);
  EXPECT_NE(notes_.find("resumed after iteration 2 (lambda "), std::string::npos) << notes_;
  EXPECT_NE(notes_.find("c_sup = 5.0 B per decision (from the checkpoint)"), std::string::npos)
      << notes_;
  InProcessEpisodes again((*second)->scenario(), o_.seed, o_.threads, o_.reward);
  ASSERT_TRUE((*second)->run(again).ok());
  std::stringstream csv(read_file(dir_ / "training.csv"));
  std::string line;
  // The provenance of the run that started the file, then the header.
  const std::string preamble = training_csv_preamble((*first)->provenance());
  for (size_t lines = std::count(preamble.begin(), preamble.end(), '\n'); lines > 0; --lines) {
    ASSERT_TRUE(std::getline(csv, line));
    EXPECT_EQ(line.rfind("# ", 0), 0u) << line;
  }
  std::getline(csv, line);
  EXPECT_EQ(line + "\n", kTrainingCsvHeader);
  for (int expected = 1; expected <= 4; ++expected) {
    ASSERT_TRUE(std::getline(csv, line));
    EXPECT_EQ(line.substr(0, line.find(',')), std::to_string(expected));
  }
  EXPECT_FALSE(std::getline(csv, line));
  EXPECT_NE(notes_.find("4 iterations; policy in "), std::string::npos) << notes_;
  auto policy = agent::GatePolicy::load((dir_ / "policy.pb").string());
  EXPECT_TRUE(policy.ok());
}

TEST_F(TrainingRunTest, ThePoliciesAndTheCurveSayWhatMadeThem) {
  o_.command_line = "tacc_trainer --scenario 'my sar.json' --seed 1";
  auto run = open();
  ASSERT_TRUE(run.ok()) << run.error().message;
  InProcessEpisodes source((*run)->scenario(), o_.seed, o_.threads, o_.reward);
  ASSERT_TRUE((*run)->run(source).ok());
  auto policy = agent::GatePolicy::load((dir_ / "policy.pb").string());
  ASSERT_TRUE(policy.ok()) << policy.error().message;
  const idl::Provenance& p = policy->provenance();
  EXPECT_EQ(p.tool(), "tacc_trainer");
  EXPECT_FALSE(p.tool_version().empty());
  EXPECT_EQ(p.command_line(), o_.command_line);
  EXPECT_EQ(p.scenario_file(), o_.scenario_path);
  EXPECT_EQ(p.scenario_digest(), agent::fnv1a_hex((*run)->scenario().SerializeAsString()));
  EXPECT_EQ(p.seed(), o_.seed);
  EXPECT_EQ(policy->checksum().size(), 16u);
  auto checkpoint = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(checkpoint.ok());
  EXPECT_EQ(checkpoint->proto().policy().provenance().command_line(), o_.command_line);
  const std::string csv = read_file(dir_ / "training.csv");
  EXPECT_EQ(csv.rfind("# tool: tacc_trainer\n# tool_version: " + p.tool_version() +
                          "\n# command_line: " + o_.command_line + "\n# scenario_file: " +
                          o_.scenario_path + "\n# scenario_digest: " + p.scenario_digest() +
                          "\n# seed: 1\n" + kTrainingCsvHeader,
                      0),
            0u)
      << csv;
}

TEST_F(TrainingRunTest, AResumeWithoutACheckpointIsRefusedAsBadInput) {
  o_.resume = true;
  auto run = open();
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(exit_code(run.error()), 2);
  EXPECT_EQ(run.error().message.rfind("--resume: \"", 0), 0u) << run.error().message;
}

TEST_F(TrainingRunTest, AResumeWithAnotherAlgorithmIsRefused) {
  auto first = open();
  ASSERT_TRUE(first.ok());
  FailingSource interrupted(Error::interrupted("interrupted"));
  ASSERT_FALSE((*first)->run(interrupted).ok());
  o_.resume = true;
  o_.algorithm = Algorithm::kA2po;
  auto run = open();
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.error().code, Code::kInvalidArgument);
  EXPECT_EQ(run.error().message, "--resume: the checkpoint was trained with --algorithm mocpo");
}

TEST_F(TrainingRunTest, AStopRequestCheckpointsTheIterationsDone) {
  std::atomic<bool> stop{true};
  auto run = TrainingRun::open(o_, output_, &stop);
  ASSERT_TRUE(run.ok());
  InProcessEpisodes source((*run)->scenario(), o_.seed, o_.threads, o_.reward);
  const Status st = (*run)->run(source);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(exit_code(st.error()), 130);
  auto c = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->iteration(), 0);
  EXPECT_TRUE(fs::exists(dir_ / "policy.pb"));
}

TEST_F(TrainingRunTest, FailedEpisodesCheckpointAndEndTheRunAsAFailure) {
  auto run = open();
  ASSERT_TRUE(run.ok());
  // Even an error of a kind that would mean bad input is a failure of the run here.
  FailingSource failing(Error::invalid_argument("agent 4 was not ready"));
  const Status st = (*run)->run(failing);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(exit_code(st.error()), 1);
  EXPECT_EQ(st.message(), "iteration 1: agent 4 was not ready");
  EXPECT_TRUE(fs::exists(dir_ / "checkpoint.pb"));
}

TEST_F(TrainingRunTest, SelectionKeepsTheBestPolicyAndListsEveryCandidate) {
  o_.select_every = 1;
  o_.select_first_seed = 900001;
  o_.select_last_seed = 900002;
  auto run = open();
  ASSERT_TRUE(run.ok());
  InProcessEpisodes source((*run)->scenario(), o_.seed, o_.threads, o_.reward);
  ASSERT_TRUE((*run)->run(source).ok());
  std::stringstream csv(read_file(dir_ / "selection.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line,
            "iteration,episode_reward,convergence_frame,bytes_per_decision,within_limit,best");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 2);
  EXPECT_TRUE(fs::exists(dir_ / "best_policy.pb"));
}

TEST_F(TrainingRunTest, AMissingScenarioIsBadInput) {
  o_.scenario_path = (dir_ / "none.json").string();
  auto run = open();
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.error().code, Code::kNotFound);
  EXPECT_FALSE(fs::exists(dir_));
}

}  // namespace
}  // namespace tacc::trainer
