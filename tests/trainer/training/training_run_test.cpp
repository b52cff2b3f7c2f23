#include "trainer/training/training_run.hpp"

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <tuple>

#include "trainer/training/checkpoint.hpp"
#include "trainer/training/run_files.hpp"
#include "trainer/training/run_settings.hpp"

namespace tacc::trainer {
namespace {

namespace fs = std::filesystem;

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A CSV's data rows: its "#" lines and header skipped.
std::vector<std::string> data_rows(const fs::path& p) {
  std::stringstream in(read_file(p));
  std::vector<std::string> out;
  bool header = false;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (header) out.push_back(line);
    header = true;
  }
  return out;
}

// The first column of a CSV's rows.
std::vector<int> row_iterations(const fs::path& p) {
  std::vector<int> out;
  for (const std::string& line : data_rows(p))
    out.push_back(std::stoi(line.substr(0, line.find(','))));
  return out;
}

std::vector<int> one_to(int n) {
  std::vector<int> v;
  for (int i = 1; i <= n; ++i) v.push_back(i);
  return v;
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

// The in-process episodes, counted: every decision, the news-fits rule's sends among them, and
// whether the policy it was given had the rule.
class CountingSource final : public EpisodeSource {
 public:
  CountingSource(const idl::Scenario& scenario, uint64_t seed, RewardKind reward)
      : inner_(scenario, seed, 1, reward) {}
  Status run_iteration(const agent::GatePolicy& policy, int iteration,
                       std::vector<EpisodeOutcome>& episodes) override {
    rule_policy = rule_policy && policy.news_fits();
    auto st = inner_.run_iteration(policy, iteration, episodes);
    int d = 0, r = 0;
    for (const auto& e : episodes)
      for (const auto& x : e.decisions) ++d, r += x.by_rule;
    decisions.push_back(d);
    by_rule.push_back(r);
    return st;
  }
  std::vector<int> decisions, by_rule;
  bool rule_policy = true;

 private:
  InProcessEpisodes inner_;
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
  // Opens and runs to the end in process; the run's status (or the open's error).
  Status train() {
    auto run = open();
    if (!run) return run.error();
    InProcessEpisodes source((*run)->scenario(), (*run)->options().seed, o_.threads,
                             (*run)->options().reward);
    return (*run)->run(source);
  }
  // Loads dir_/checkpoint.pb, applies `edit`, seals it again and saves it back: a checkpoint as
  // an older build (or a hand) would have left it.
  void edit_checkpoint(const std::function<void(idl::TrainerCheckpoint&)>& edit) {
    auto c = Checkpoint::load(dir_ / "checkpoint.pb");
    ASSERT_TRUE(c.ok()) << c.error().message;
    idl::TrainerCheckpoint p = c->proto();
    edit(p);
    p.set_checksum(checkpoint_checksum(p));
    ASSERT_TRUE(Checkpoint(p).save(dir_).ok());
  }
  // Back to a plain resume: nothing given but what `flags` names.
  void resume_with(std::set<std::string> flags) {
    o_.resume = true;
    o_.given_flags = std::move(flags);
    notes_.clear();
  }
  // A bare --resume of the same directory: every other option at its default.
  void bare_resume(std::set<std::string> flags = {}) {
    TrainingOptions defaults;
    defaults.out_dir = o_.out_dir;
    defaults.trained_by = o_.trained_by;
    o_ = defaults;
    resume_with(std::move(flags));
  }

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

  resume_with({"iterations"});
  o_.iterations = 4;         // the run's total
  o_.cost_limit_bytes = -1;  // the checkpoint's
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
    if (expected == 3) {  // the resumed run says what continued it
      EXPECT_EQ(line.rfind("# resumed after iteration 2: ", 0), 0u) << line;
      ASSERT_TRUE(std::getline(csv, line));
    }
    EXPECT_EQ(line.substr(0, line.find(',')), std::to_string(expected));
  }
  EXPECT_FALSE(std::getline(csv, line));
  EXPECT_NE(notes_.find("4 iterations; policy in "), std::string::npos) << notes_;
  auto policy = agent::GatePolicy::load((dir_ / "policy.pb").string());
  EXPECT_TRUE(policy.ok());
}

// training.csv's rows without the columns that measure the machine (wall_s, decisions_per_s).
std::vector<std::string> curve_rows(const fs::path& p) {
  std::vector<std::string> out;
  for (const std::string& line : data_rows(p)) {
    std::stringstream cells(line);
    std::string cell, row;
    for (int col = 0; std::getline(cells, cell, ','); ++col)
      if (col != 13 && col != 14) row += cell + ",";
    out.push_back(row);
  }
  return out;
}

// The checkpoint keeps the optimisers' moments and the minibatch stream: a run stopped after
// iteration 2 and resumed to 4 makes the updates of the run trained to 4 in one go, weight for
// weight.
TEST_F(TrainingRunTest, AResumedRunIsTheUninterruptedRun) {
  o_.iterations = 4;
  ASSERT_TRUE(train().ok());
  const auto whole = curve_rows(dir_ / "training.csv");
  auto whole_policy = agent::GatePolicy::load((dir_ / "policy.pb").string());
  ASSERT_TRUE(whole_policy.ok());
  fs::remove_all(dir_);
  o_.iterations = 2;
  ASSERT_TRUE(train().ok());
  auto checkpoint = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(checkpoint.ok()) << checkpoint.error().message;
  EXPECT_TRUE(checkpoint->proto().has_learner());
  EXPECT_GT(checkpoint->proto().learner().actor().steps(), 0u);
  resume_with({"iterations"});
  o_.iterations = 4;
  o_.cost_limit_bytes = -1;  // the checkpoint's
  ASSERT_TRUE(train().ok());
  EXPECT_EQ(notes_.find("predates the kept optimiser state"), std::string::npos) << notes_;
  EXPECT_EQ(curve_rows(dir_ / "training.csv"), whole);
  auto resumed_policy = agent::GatePolicy::load((dir_ / "policy.pb").string());
  ASSERT_TRUE(resumed_policy.ok());
  EXPECT_EQ(resumed_policy->actor().parameters(), whole_policy->actor().parameters());

  // A checkpoint of before (no learner state) still resumes, and says what it cannot keep.
  auto old = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(old.ok());
  idl::TrainerCheckpoint proto = old->proto();
  proto.clear_learner();
  proto.set_checksum(checkpoint_checksum(proto));
  ASSERT_TRUE(Checkpoint(proto).save(dir_));
  resume_with({"iterations"});
  o_.iterations = 5;
  o_.cost_limit_bytes = -1;
  ASSERT_TRUE(train().ok());
  EXPECT_NE(notes_.find("the Adam moments and the minibatch draws restart"), std::string::npos)
      << notes_;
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
  resume_with({"algorithm"});
  o_.algorithm = Algorithm::kA2po;
  auto run = open();
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.error().code, Code::kInvalidArgument);
  EXPECT_EQ(run.error().message,
            "--resume: --algorithm a2po contradicts the checkpoint's mocpo (leave the flag out to "
            "continue with the checkpoint's, or start a new run with --force)");
  // Not given, the checkpoint's algorithm is the run's.
  resume_with({});
  auto again = open();
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ((*again)->options().algorithm, Algorithm::kMocpo);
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
  EXPECT_EQ(line + "\n", kSelectionCsvHeader);
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 2);
  EXPECT_TRUE(fs::exists(dir_ / "best_policy.pb"));
}

// A family run: episodes (and the selection's) draw their scenarios, the policy is of the latest
// feature set, and a resume continues on the family without being told.
TEST_F(TrainingRunTest, AFamilyRunDrawsItsEpisodesAndResumesOnTheFamily) {
  fs::create_directories(dir_);
  const fs::path family = dir_ / "family.json";
  std::ofstream(family) << R"({"agents": {"min": 3, "max": 6}, "tasks_per_agent": {"min": 1,
      "max": 2}, "side_m": {"min": 1500, "max": 2500}, "path_loss_exponent": {"min": 2,
      "max": 2.2}, "shadowing_sigma_db": {"min": 0, "max": 4}, "outage_p_good_to_bad": {"min": 0,
      "max": 0.01}, "interference_zones": {"min": 0, "max": 1}, "zone_radius_share": {"min": 0.1,
      "max": 0.2}, "zone_noise_rise_db": {"min": 0, "max": 10}, "obstacles": {"min": 0, "max": 1},
      "obstacle_size_share": {"min": 0.1, "max": 0.2}, "compute_frames_min": {"min": 1, "max": 1},
      "compute_frames_span": {"min": 0, "max": 2}, "slots_per_frame": {"min": 32, "max": 64},
      "queue_capacity": {"min": 2, "max": 4}, "episode_frames_base": 40,
      "episode_frames_per_agent": 5})";
  o_.scenario_path = family.string();
  o_.family = true;
  o_.out_dir = dir_ / "run";
  o_.episodes_per_iteration = 3;
  o_.select_every = 1;
  o_.select_first_seed = 900001;
  o_.select_last_seed = 900002;
  auto run = open();
  ASSERT_TRUE(run.ok()) << run.error().message;
  InProcessEpisodes source((*run)->episode_scenarios(), o_.seed, o_.threads, o_.reward);
  std::vector<EpisodeOutcome> episodes(3);
  ASSERT_TRUE(source.run_iteration((*run)->learner().policy(), 0, episodes).ok());
  std::set<int> sizes;
  for (const auto& e : episodes) sizes.insert(e.num_agents);
  EXPECT_GT(sizes.size(), 1u);  // three draws, not one scenario
  ASSERT_TRUE((*run)->run(source).ok()) << notes_;
  EXPECT_EQ(row_iterations(o_.out_dir / "selection.csv"), one_to(2));
  auto policy = agent::GatePolicy::load((o_.out_dir / "policy.pb").string());
  ASSERT_TRUE(policy.ok()) << policy.error().message;
  EXPECT_EQ(policy->feature_set(), agent::kLatestFeatureSet);
  EXPECT_EQ(policy->provenance().scenario_file(), fs::absolute(family).string());

  resume_with({"iterations"});
  o_.family = false;
  o_.scenario_path.clear();
  o_.iterations = 3;
  auto again = open();
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_TRUE((*again)->options().family);
  EXPECT_TRUE((*again)->episode_scenarios().is_family());
  resume_with({"scenario"});
  o_.scenario_path = std::string(TACC_SOURCE_DIR) + "/launch/scenarios/sar_10uav_20tasks.json";
  auto contradicted = open();
  ASSERT_FALSE(contradicted.ok());
  EXPECT_NE(contradicted.error().message.find("contradicts the checkpoint's a family"),
            std::string::npos)
      << contradicted.error().message;
}

TEST_F(TrainingRunTest, AMissingScenarioIsBadInput) {
  o_.scenario_path = (dir_ / "none.json").string();
  auto run = open();
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.error().code, Code::kNotFound);
  EXPECT_FALSE(fs::exists(dir_));
}

// The defect: --resume continued a --reward conflicts run with the default reward (episode reward
// from -75.8 to 0.0) and took another seed or aggregation without a word. Every setting that
// shapes the run now comes from the checkpoint.
TEST_F(TrainingRunTest, AResumeTakesEverySettingThatShapesTheRunFromTheCheckpoint) {
  o_.reward = RewardKind::kEq3;  // not the default, so that a default would show
  o_.seed = 3;
  o_.aggregation = Aggregation::kPad;
  o_.episodes_per_iteration = 2;
  o_.constrained = false;
  o_.select_every = 2;
  o_.select_first_seed = 900001;
  o_.select_last_seed = 900001;
  o_.iterations = 2;
  ASSERT_TRUE(train().ok());

  bare_resume();
  auto run = open();
  ASSERT_TRUE(run.ok()) << run.error().message;
  const TrainingOptions& r = (*run)->options();
  EXPECT_EQ(r.reward, RewardKind::kEq3);
  EXPECT_EQ(r.seed, 3u);
  EXPECT_EQ(r.aggregation, Aggregation::kPad);
  EXPECT_EQ(r.episodes_per_iteration, 2);
  EXPECT_FALSE(r.constrained);
  EXPECT_EQ(r.select_every, 2);
  EXPECT_EQ(r.select_last_seed, 900001u);
  EXPECT_EQ(r.iterations, 2);  // the checkpoint's total
  EXPECT_EQ(r.cost_limit_bytes, 5);
  // The scenario, not given, is the checkpoint's file.
  EXPECT_EQ(fs::path(r.scenario_path), fs::absolute(std::string(TACC_SOURCE_DIR) +
                                                    "/launch/scenarios/sar_10uav_20tasks.json"));
  EXPECT_FALSE((*run)->learner().options().constrained);
  EXPECT_EQ((*run)->learner().options().seed, 3u);
}

// The learning flags: the networks of the sizes given, the settings recorded in the policy and
// the checkpoint, and a bare --resume continuing with them.
TEST_F(TrainingRunTest, LearningSettingsAreRecordedAndKeptByAResume) {
  o_.learner.actor.hidden = 8;
  o_.learner.actor.layers = 1;
  o_.learner.critic.hidden = 16;
  o_.learner.clip = 0.3;
  o_.learner.entropy_coef = 0.05;
  o_.learner.gae_lambda = 0.9;
  o_.learner.epochs = 2;
  o_.learner.actor_adam.learning_rate = 1e-3;
  o_.learner.episode_weights = EpisodeWeights::kEpisodes;
  ASSERT_TRUE(train().ok());
  auto policy = agent::GatePolicy::load((dir_ / "policy.pb").string());
  ASSERT_TRUE(policy.ok()) << policy.error().message;
  EXPECT_EQ(policy->actor().shape().hidden, 8);
  EXPECT_EQ(policy->actor().shape().layers, 1);
  const idl::LearningSettings& l = policy->learning();
  EXPECT_EQ(l.actor_hidden(), 8u);
  EXPECT_EQ(l.critic_hidden(), 16u);
  EXPECT_DOUBLE_EQ(l.clip(), 0.3);
  EXPECT_DOUBLE_EQ(l.entropy_coef(), 0.05);
  EXPECT_DOUBLE_EQ(l.gae_lambda(), 0.9);
  EXPECT_EQ(l.epochs(), 2u);
  EXPECT_DOUBLE_EQ(l.actor_adam().learning_rate(), 1e-3);
  EXPECT_EQ(l.episode_weights(), 1u);
  auto checkpoint = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(checkpoint.ok());
  EXPECT_EQ(checkpoint->proto().run().learning().SerializeAsString(), l.SerializeAsString());

  bare_resume({"iterations"});
  o_.iterations = 3;
  auto run = open();
  ASSERT_TRUE(run.ok()) << run.error().message;
  const MocpoOptions& m = (*run)->learner().options();
  EXPECT_EQ(m.actor.hidden, 8);
  EXPECT_EQ(m.actor.layers, 1);
  EXPECT_EQ(m.critic.hidden, 16);
  EXPECT_DOUBLE_EQ(m.clip, 0.3);
  EXPECT_EQ(m.epochs, 2);
  EXPECT_EQ(m.episode_weights, EpisodeWeights::kEpisodes);
}

// --cost-before-tstar is recorded in the checkpoint only when it is not 1 (so that every other
// run's checkpoint stays as it was), a bare resume continues with it, and it changes what the
// learner is charged: a weight of 0 leaves only the bytes after t* in the cost.
TEST_F(TrainingRunTest, TheCostBeforeTstarIsKeptByTheCheckpointAndChangesTheCost) {
  const TrainingOptions first = o_;
  ASSERT_TRUE(train().ok());
  auto plain = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(plain->proto().run().has_cost_before_tstar());
  const std::vector<std::string> plain_curve = curve_rows(dir_ / "training.csv");

  o_ = first;
  o_.force = true;
  o_.cost_before_tstar = 0.0;
  ASSERT_TRUE(train().ok()) << notes_;
  EXPECT_NE(notes_.find("count 0 x in the cost (--cost-before-tstar)"), std::string::npos)
      << notes_;
  auto weighed = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(weighed.ok());
  ASSERT_TRUE(weighed->proto().run().has_cost_before_tstar());
  EXPECT_EQ(weighed->proto().run().cost_before_tstar(), 0.0);
  // The learner saw other costs: lambda and the mean cost differ from the first iteration on.
  const std::vector<std::string> weighed_curve = curve_rows(dir_ / "training.csv");
  ASSERT_EQ(weighed_curve.size(), plain_curve.size());
  ASSERT_FALSE(plain_curve.empty());
  EXPECT_NE(weighed_curve.front(), plain_curve.front());

  bare_resume();
  auto run = open();
  ASSERT_TRUE(run.ok()) << run.error().message;
  EXPECT_EQ((*run)->options().cost_before_tstar, 0.0);
}

TEST_F(TrainingRunTest, AFlagThatContradictsTheCheckpointIsRefusedWithBothValues) {
  o_.select_every = 2;
  o_.select_first_seed = 900001;
  o_.select_last_seed = 900001;
  o_.select_rule = SelectRule::kEventTstar;  // whose bound --select-tolerance sets
  ASSERT_TRUE(train().ok());
  const TrainingOptions first = o_;
  const std::string tail =
      " (leave the flag out to continue with the checkpoint's, or start a new run with --force)";
  const std::vector<std::tuple<std::string, std::function<void(TrainingOptions&)>, std::string>>
      cases = {
          {"seed", [](auto& o) { o.seed = 2; }, "--seed 2 contradicts the checkpoint's 1"},
          {"reward", [](auto& o) { o.reward = RewardKind::kEq3; },
           "--reward eq3 contradicts the checkpoint's conflicts"},
          {"aggregation", [](auto& o) { o.aggregation = Aggregation::kDiscard; },
           "--aggregation discard contradicts the checkpoint's splice"},
          {"algorithm", [](auto& o) { o.algorithm = Algorithm::kMacpo; },
           "--algorithm macpo contradicts the checkpoint's mocpo"},
          {"cost-limit-bytes", [](auto& o) { o.cost_limit_bytes = 40; },
           "--cost-limit-bytes 40 contradicts the checkpoint's 5 (c_sup in bytes per decision)"},
          {"episodes-per-iteration", [](auto& o) { o.episodes_per_iteration = 3; },
           "--episodes-per-iteration 3 contradicts the checkpoint's 1"},
          {"unconstrained", [](auto& o) { o.constrained = false; },
           "--unconstrained contradicts the checkpoint's constrained run (lambda is learnt)"},
          {"select-every", [](auto& o) { o.select_every = 5; },
           "--select-every 5 contradicts the checkpoint's 2"},
          {"select-seeds", [](auto& o) { o.select_last_seed = 900004; },
           "--select-seeds 900001-900004 contradicts the checkpoint's 900001-900001"},
          {"clip", [](auto& o) { o.learner.clip = 0.3; },
           "--clip 0.3 contradicts the checkpoint's 0.2"},
          {"actor-hidden", [](auto& o) { o.learner.actor.hidden = 16; },
           "--actor-hidden 16 contradicts the checkpoint's 32"},
          {"critic-lr", [](auto& o) { o.learner.critic_adam.learning_rate = 0.01; },
           "--critic-lr 0.01 contradicts the checkpoint's 0.001"},
          {"epochs", [](auto& o) { o.learner.epochs = 7; },
           "--epochs 7 contradicts the checkpoint's 4"},
          {"episode-weights",
           [](auto& o) { o.learner.episode_weights = EpisodeWeights::kEpisodes; },
           "--episode-weights episodes contradicts the checkpoint's decisions"},
          {"cost-before-tstar", [](auto& o) { o.cost_before_tstar = 0.5; },
           "--cost-before-tstar 0.5 contradicts the checkpoint's 1"},
          {"select-rule", [](auto& o) { o.select_rule = SelectRule::kReward; },
           "--select-rule reward contradicts the checkpoint's event-tstar"},
          {"select-tolerance", [](auto& o) { o.select_tolerance.mean_excess = 0.01; },
           "--select-tolerance 1,1,0.01 contradicts the checkpoint's 1,1,0"},
          {"select-thresholds",
           [](auto& o) {
             o.select_thresholds = {0.4, 0.3};
           },
           "--select-thresholds 0.4,0.3 contradicts the checkpoint's 0.5"},
          {"drop-features", [](auto& o) { o.dropped_features = {"queue_fill"}; },
           "--drop-features queue_fill contradicts the checkpoint's none"},
      };
  const std::string checkpoint = read_file(dir_ / "checkpoint.pb");
  for (const auto& [flag, change, message] : cases) {
    o_ = first;
    change(o_);
    resume_with({flag});
    auto run = open();
    ASSERT_FALSE(run.ok()) << flag;
    EXPECT_EQ(exit_code(run.error()), 2) << flag;
    EXPECT_EQ(run.error().message, "--resume: " + message + tail);
    o_ = first;  // the same value given again is no contradiction
    resume_with({flag});
    EXPECT_TRUE(open().ok()) << flag;
  }
  EXPECT_EQ(read_file(dir_ / "checkpoint.pb"), checkpoint);  // refusals change nothing
  // --threads and --checkpoint-every do not shape the run: they may differ.
  o_ = first;
  o_.threads = 1;
  o_.checkpoint_every = 7;
  resume_with({"threads", "checkpoint-every"});
  EXPECT_TRUE(open().ok());
}

TEST_F(TrainingRunTest, AnotherScenarioIsRefusedByItsDigest) {
  ASSERT_TRUE(train().ok());
  const std::string text = read_file(o_.scenario_path);
  fs::create_directories(dir_ / "other");
  const fs::path other = dir_ / "other" / "sar.json";
  // The same scenario with one more space in it has the same message, so the same digest.
  std::ofstream(other) << " " << text;
  o_.scenario_path = other.string();
  resume_with({"scenario"});
  EXPECT_TRUE(open().ok());
  auto file = agent::load_scenario_file(other.string());
  ASSERT_TRUE(file.ok());
  file->set_name(file->name() + " edited");
  std::string json;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(*file, &json).ok());
  std::ofstream(other, std::ios::trunc) << json;
  auto run = open();
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(exit_code(run.error()), 2);
  EXPECT_EQ(run.error().message.rfind("--resume: --scenario " + other.string() + ": digest ", 0),
            0u)
      << run.error().message;
  EXPECT_NE(run.error().message.find(" contradicts the checkpoint's "), std::string::npos);
}

// The defect: --iterations counted extra iterations after a resume.
TEST_F(TrainingRunTest, IterationsAreTheRunsTotalAlsoAfterAResume) {
  o_.iterations = 2;
  ASSERT_TRUE(train().ok());
  o_.iterations = 3;
  resume_with({"iterations"});
  ASSERT_TRUE(train().ok());
  EXPECT_EQ(row_iterations(dir_ / "training.csv"), one_to(3));
  auto c = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->iteration(), 3);
  EXPECT_EQ(c->proto().run().iterations(), 3u);
  // Not given: the checkpoint's total, reached already: nothing to do.
  resume_with({});
  ASSERT_TRUE(train().ok());
  EXPECT_EQ(row_iterations(dir_ / "training.csv"), one_to(3));
  EXPECT_NE(notes_.find("3 iterations; policy in "), std::string::npos) << notes_;
  // Below the iterations done: refused.
  o_.iterations = 2;
  resume_with({"iterations"});
  auto run = open();
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(exit_code(run.error()), 2);
  EXPECT_EQ(run.error().message,
            "--resume: --iterations 2: the checkpoint has done 3 iterations already "
            "(--iterations is the run's total)");
}

// The defect: after kill -9 and a resume, training.csv repeated iterations 11-13. Here the
// training process is killed with SIGKILL after iteration 5's rows, two iterations after its
// checkpoint at 3 (a selection row and best_policy.pb past the checkpoint too).
TEST_F(TrainingRunTest, AKillBetweenCheckpointsNeitherRepeatsNorLosesARow) {
  o_.iterations = 7;
  o_.checkpoint_every = 3;
  o_.select_every = 1;
  o_.select_first_seed = 900001;
  o_.select_last_seed = 900002;
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    TrainingOutput output;  // iteration 5's row is written when its progress line comes
    output.progress = [](const std::string& line) {
      if (line.rfind("iter 5/", 0) == 0) raise(SIGKILL);
    };
    auto run = TrainingRun::open(o_, output);
    if (!run) _exit(3);
    InProcessEpisodes source((*run)->scenario(), o_.seed, o_.threads, o_.reward);
    (void)(*run)->run(source);
    _exit(4);  // not killed
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "status " << status;
  // What the kill left: rows past the checkpoint.
  auto killed = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(killed.ok()) << killed.error().message;
  ASSERT_EQ(killed->iteration(), 3);
  ASSERT_EQ(row_iterations(dir_ / "training.csv"), one_to(5));
  ASSERT_EQ(row_iterations(dir_ / "selection.csv"), one_to(4));

  resume_with({});
  ASSERT_TRUE(train().ok()) << notes_;
  EXPECT_EQ(row_iterations(dir_ / "training.csv"), one_to(7));
  EXPECT_EQ(row_iterations(dir_ / "selection.csv"), one_to(7));
  // best_policy.pb is the last candidate selection.csv marks best, whatever the kill left.
  std::stringstream sel(read_file(dir_ / "selection.csv"));
  std::string line;
  std::getline(sel, line);
  int last_best = 0;
  while (std::getline(sel, line)) {
    std::vector<std::string> c;
    std::stringstream f(line);
    for (std::string cell; std::getline(f, cell, ',');) c.push_back(cell);
    ASSERT_EQ(c.size(), 9u) << line;
    if (c[5] == "1") last_best = std::stoi(c[0]);
  }
  if (last_best > 0) {
    auto best = agent::GatePolicy::load((dir_ / "best_policy.pb").string());
    ASSERT_TRUE(best.ok()) << best.error().message;
    auto c = Checkpoint::load(dir_ / "checkpoint.pb");
    ASSERT_TRUE(c.ok());
    EXPECT_EQ(c->proto().selection().best_iteration(), static_cast<uint32_t>(last_best));
    EXPECT_EQ(c->proto().selection().best_policy().checksum(), best->checksum());
  } else {
    EXPECT_FALSE(fs::exists(dir_ / "best_policy.pb"));
  }
}

TEST_F(TrainingRunTest, AResumeCutsACsvRowThatACrashLeftHalfWritten) {
  o_.iterations = 2;
  ASSERT_TRUE(train().ok());
  std::ofstream(dir_ / "training.csv", std::ios::app) << "3,1,812,-1.2";  // no newline
  o_.iterations = 3;
  resume_with({"iterations"});
  ASSERT_TRUE(train().ok());
  EXPECT_EQ(row_iterations(dir_ / "training.csv"), one_to(3));
}

// The defect: an iteration count >= 2^31 in a checkpoint went negative.
TEST_F(TrainingRunTest, ACheckpointCountFrom2To31OnIsRefusedCleanly) {
  ASSERT_TRUE(train().ok());
  auto c = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(c.ok());
  idl::TrainerCheckpoint p = c->proto();
  p.set_iteration(uint32_t{1} << 31);
  p.set_checksum(checkpoint_checksum(p));
  ASSERT_TRUE(Checkpoint(p).save(dir_).ok());
  resume_with({});
  auto run = open();
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(exit_code(run.error()), 2);
  EXPECT_NE(run.error().message.find(": iteration 2147483648 beyond 1000000"), std::string::npos)
      << run.error().message;
}

// The defect: a fresh run into an old folder overwrote training.csv and left the old
// best_policy.pb and selection.csv beside it.
TEST_F(TrainingRunTest, AFreshRunRefusesAFolderThatHoldsARunUnlessForced) {
  o_.select_every = 1;
  o_.select_first_seed = 900001;
  o_.select_last_seed = 900001;
  ASSERT_TRUE(train().ok());
  std::ofstream(dir_ / "best_policy.pb") << "old";  // whether or not a candidate qualified
  std::ofstream(dir_ / "notes.txt") << "mine";
  const std::string csv = read_file(dir_ / "training.csv");
  o_.select_every = 0;
  auto refused = open();
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(exit_code(refused.error()), 2);
  EXPECT_EQ(refused.error().message,
            dir_.string() +
                " holds a run (training.csv, checkpoint.pb, policy.pb, best_policy.pb, "
                "selection.csv): --resume continues it, --force replaces it");
  EXPECT_EQ(read_file(dir_ / "training.csv"), csv);
  o_.force = true;
  ASSERT_TRUE(train().ok());
  EXPECT_FALSE(fs::exists(dir_ / "best_policy.pb"));
  EXPECT_FALSE(fs::exists(dir_ / "selection.csv"));
  EXPECT_EQ(read_file(dir_ / "notes.txt"), "mine");  // not a run file: left alone
  EXPECT_EQ(row_iterations(dir_ / "training.csv"), one_to(2));
  EXPECT_EQ(run_files_in(dir_),
            (std::vector<std::string>{"training.csv", "checkpoint.pb", "policy.pb"}));
}

TEST_F(TrainingRunTest, TheClosingNotesNameThePolicyToUse) {
  ASSERT_TRUE(train().ok());
  EXPECT_NE(notes_.find("policy to use: " + (dir_ / "policy.pb").string() + " (the final iterate"),
            std::string::npos)
      << notes_;
}

// The defect: after 30 iterations selection kept a policy that never transmits and never
// converges. With c_sup at 5 B per decision this run's second iterate is such a policy (on the
// selection seeds: 0 B per decision, so within the limit, t* censored at the episode's end): the
// old rule, feasible before infeasible, kept it over the first, which converges.
// The safety floor (nodes.floor_rounds) would make the silent iterate send its repairs, so it is
// off here: the selection rule must hold for a policy that is silent for whatever reason.
TEST_F(TrainingRunTest, SelectionNeverKeepsTheIterateThatStoppedTransmitting) {
  const std::string text = read_file(o_.scenario_path);
  ASSERT_EQ(text.find("\"nodes\""), std::string::npos);
  fs::create_directories(dir_);
  const fs::path unfloored = dir_ / "unfloored.json";
  std::ofstream(unfloored) << "{\"nodes\": {\"floor_rounds\": 0}, "
                           << text.substr(text.find('{') + 1);
  o_.scenario_path = unfloored.string();
  o_.select_every = 1;
  o_.select_first_seed = 900001;
  o_.select_last_seed = 900002;
  ASSERT_TRUE(train().ok());
  std::stringstream csv(read_file(dir_ / "selection.csv"));
  std::string line;
  std::getline(csv, line);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(csv, line)) {
    rows.emplace_back();
    std::stringstream f(line);
    for (std::string cell; std::getline(f, cell, ',');) rows.back().push_back(cell);
  }
  ASSERT_EQ(rows.size(), 2u);
  // iteration,reward,t*,bytes,within_limit,best,converged_share,transmit_share,qualifies
  EXPECT_EQ(rows[0][5], "1");
  EXPECT_EQ(rows[0][8], "1");
  ASSERT_EQ(rows[1][4], "1") << "iteration 2 is meant to be within the limit (it sends nothing)";
  ASSERT_EQ(rows[1][7], "0") << "iteration 2 is meant to never transmit";
  EXPECT_EQ(rows[1][6], "0");
  EXPECT_EQ(rows[1][8], "0");
  EXPECT_EQ(rows[1][5], "0");  // not kept
  auto best = agent::GatePolicy::load((dir_ / "best_policy.pb").string());
  ASSERT_TRUE(best.ok()) << best.error().message;
  auto c = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->proto().selection().best_iteration(), 1u);
  EXPECT_EQ(c->proto().selection().best_policy().checksum(), best->checksum());
  EXPECT_NE(notes_.find("policy to use: " + (dir_ / "best_policy.pb").string() +
                        " (iteration 1, chosen on the selection seeds: "),
            std::string::npos)
      << notes_;
}

// The same run choosing at iteration 2 only: no candidate qualifies, and the run says so.
TEST_F(TrainingRunTest, WhenNoCandidateQualifiesTheRunSaysSoAndKeepsNone) {
  o_.select_every = 2;
  o_.select_first_seed = 900001;
  o_.select_last_seed = 900002;
  ASSERT_TRUE(train().ok());
  EXPECT_EQ(row_iterations(dir_ / "selection.csv"), std::vector<int>{2});
  EXPECT_FALSE(fs::exists(dir_ / "best_policy.pb"));
  EXPECT_NE(notes_.find("no candidate qualified: none of the selection rounds converged on every "
                        "selection seed (900001-900002), so there is no best_policy.pb; " +
                        (dir_ / "policy.pb").string() + " is the final iterate"),
            std::string::npos)
      << notes_;
}

// How the selection chooses and the dropped features are recorded in the checkpoint: a bare
// resume judges the rounds after it as before (not by the defaults: one threshold, 0.5), keeps
// keeping candidates and keeps the features dropped. A checkpoint from before they were
// recorded takes the flags as given.
TEST_F(TrainingRunTest, ABareResumeKeepsTheSelectionsRuleBoundThresholdsAndDroppedFeatures) {
  o_.select_every = 2;
  o_.select_first_seed = 900001;
  o_.select_last_seed = 900001;
  o_.select_rule = SelectRule::kEventTstar;
  o_.select_tolerance = {1.5, 2.0, 0.01};
  o_.select_thresholds = {0.4, 0.3};
  o_.select_keep_candidates = true;
  o_.dropped_features = {"queue_fill"};
  ASSERT_TRUE(train().ok()) << notes_;
  auto c = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(c.ok());
  ASSERT_TRUE(c->proto().run().has_selection());
  const idl::SelectionSettings& sel = c->proto().run().selection();
  EXPECT_EQ(sel.rule(), "event-tstar");
  EXPECT_EQ(sel.tolerance_factor(), 1.5);
  EXPECT_EQ(sel.tolerance_frames(), 2.0);
  EXPECT_EQ(sel.tolerance_mean_excess(), 0.01);
  EXPECT_EQ(std::vector<double>(sel.thresholds().begin(), sel.thresholds().end()),
            (std::vector<double>{0.4, 0.3}));
  EXPECT_TRUE(sel.keep_candidates());

  bare_resume({"iterations"});
  o_.iterations = 4;
  {
    auto run = open();
    ASSERT_TRUE(run.ok()) << run.error().message;
    const TrainingOptions& r = (*run)->options();
    EXPECT_EQ(r.select_rule, SelectRule::kEventTstar);
    EXPECT_EQ(r.select_tolerance.factor, 1.5);
    EXPECT_EQ(r.select_tolerance.frames, 2.0);
    EXPECT_EQ(r.select_tolerance.mean_excess, 0.01);
    EXPECT_EQ(r.select_thresholds, (std::vector<double>{0.4, 0.3}));
    EXPECT_TRUE(r.select_keep_candidates);
    EXPECT_EQ(r.dropped_features, std::vector<std::string>{"queue_fill"});
  }
  // Restating the checkpoint's values is no contradiction: the tolerance (event-tstar's, which
  // the flags alone could not know on a resume), the features in another order.
  bare_resume({"iterations", "select-tolerance", "drop-features"});
  o_.iterations = 4;
  o_.select_tolerance = {1.5, 2.0, 0.01};
  o_.dropped_features = {"queue_fill"};
  EXPECT_TRUE(open().ok());
  EXPECT_EQ(notes_.find("predates recorded selection"), std::string::npos) << notes_;
  // The resumed rounds try both thresholds, as the first ones did.
  ASSERT_TRUE(train().ok()) << notes_;
  EXPECT_TRUE(fs::exists(dir_ / "candidates" / candidate_file_name(4, 0.4)));
  EXPECT_TRUE(fs::exists(dir_ / "candidates" / candidate_file_name(4, 0.3)));

  // An older checkpoint (no selection settings): the flags as given, here the defaults.
  edit_checkpoint([](idl::TrainerCheckpoint& p) { p.mutable_run()->clear_selection(); });
  bare_resume({"iterations", "select-rule"});
  o_.iterations = 6;
  o_.select_rule = SelectRule::kEventTstar;
  auto run = open();
  ASSERT_TRUE(run.ok()) << run.error().message;
  EXPECT_EQ(run->get()->options().select_tolerance.factor, 1.0);
  EXPECT_TRUE(run->get()->options().select_thresholds.empty());
  EXPECT_FALSE(run->get()->options().select_keep_candidates);
  EXPECT_TRUE(run->get()->options().dropped_features.empty());
  // ... and says so, with what it goes on with.
  EXPECT_NE(notes_.find("the checkpoint predates recorded selection settings and dropped "
                        "features: the run goes on with --drop-features none, and its selection "
                        "rounds choose by --select-rule event-tstar --select-tolerance 1,1,0 "
                        "--select-thresholds 0.5 (the flags as given here"),
            std::string::npos)
      << notes_;
}

// --select-average: each round judges the moving average of the gate's weights (the weights
// themselves after the first update), the checkpoint keeps the average and its decay, and a
// resume goes on averaging where the run stopped; a resume that contradicts the decay is
// refused, and one from a checkpoint without the average says that it starts again.
TEST_F(TrainingRunTest, SelectionJudgesTheMovingAverageOfTheWeightsAndAResumeKeepsIt) {
  o_.select_every = 1;
  o_.select_first_seed = 900001;
  o_.select_last_seed = 900001;
  o_.select_keep_candidates = true;
  o_.select_average = 0.75;
  o_.iterations = 2;
  ASSERT_TRUE(train().ok()) << notes_;
  EXPECT_NE(notes_.find("selection judges the moving average of the gate's weights "
                        "(--select-average 0.75: a memory of about 4 iterations)"),
            std::string::npos)
      << notes_;
  auto weights_of = [&](const fs::path& file) {
    auto p = agent::GatePolicy::load(file.string());
    EXPECT_TRUE(p.ok()) << file;
    return p.ok() ? Eigen::VectorXd(p->actor().parameters()) : Eigen::VectorXd();
  };
  const Eigen::VectorXd first = weights_of(dir_ / "candidates" / candidate_file_name(1, 0.5));
  const Eigen::VectorXd second = weights_of(dir_ / "candidates" / candidate_file_name(2, 0.5));
  const Eigen::VectorXd after_two = weights_of(dir_ / "policy.pb");
  ASSERT_EQ(first.size(), after_two.size());
  EXPECT_GT((first - after_two).norm(), 0.0);  // the update moved the weights
  EXPECT_LT((second - (0.75 * first + 0.25 * after_two)).lpNorm<Eigen::Infinity>(), 1e-12);
  auto c = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->proto().run().selection().average(), 0.75);
  ASSERT_EQ(c->proto().selection_average_size(), second.size());
  EXPECT_LT((Eigen::Map<const Eigen::VectorXd>(c->proto().selection_average().data(),
                                               c->proto().selection_average_size()) -
             second)
                .lpNorm<Eigen::Infinity>(),
            1e-12);

  bare_resume({"iterations", "select-average"});
  o_.iterations = 3;
  o_.select_average = 0.5;
  auto contradicted = open();
  ASSERT_FALSE(contradicted.ok());
  EXPECT_NE(contradicted.error().message.find("--select-average 0.5"), std::string::npos)
      << contradicted.error().message;
  EXPECT_NE(contradicted.error().message.find("0.75"), std::string::npos)
      << contradicted.error().message;

  bare_resume({"iterations"});
  o_.iterations = 3;
  ASSERT_TRUE(train().ok()) << notes_;
  const Eigen::VectorXd third = weights_of(dir_ / "candidates" / candidate_file_name(3, 0.5));
  const Eigen::VectorXd after_three = weights_of(dir_ / "policy.pb");
  EXPECT_LT((third - (0.75 * second + 0.25 * after_three)).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_EQ(notes_.find("no running average"), std::string::npos) << notes_;

  // A checkpoint without the average (as if written before it was kept): the average starts
  // again from the checkpoint's weights, and the run says so.
  edit_checkpoint([](idl::TrainerCheckpoint& p) { p.clear_selection_average(); });
  bare_resume({"iterations"});
  o_.iterations = 4;
  ASSERT_TRUE(train().ok()) << notes_;
  EXPECT_NE(notes_.find("the checkpoint has no running average of the gate's weights "
                        "(--select-average): it starts again from the checkpoint's weights"),
            std::string::npos)
      << notes_;
  const Eigen::VectorXd fourth = weights_of(dir_ / "candidates" / candidate_file_name(4, 0.5));
  const Eigen::VectorXd after_four = weights_of(dir_ / "policy.pb");
  EXPECT_LT((fourth - (0.75 * after_three + 0.25 * after_four)).lpNorm<Eigen::Infinity>(), 1e-12);
}

// A resume that asks for an average on a run without selection rounds is refused, also from a
// checkpoint that predates the recorded selection settings (which the flags could not check).
TEST_F(TrainingRunTest, AnAverageWithoutSelectionRoundsIsRefusedOnResume) {
  ASSERT_TRUE(train().ok()) << notes_;  // no selection rounds
  bare_resume({"iterations", "select-average"});
  o_.iterations = 3;
  o_.select_average = 0.5;
  auto recorded = open();
  ASSERT_FALSE(recorded.ok());
  EXPECT_NE(recorded.error().message.find("--select-average 0.5"), std::string::npos)
      << recorded.error().message;
  edit_checkpoint([](idl::TrainerCheckpoint& p) { p.mutable_run()->clear_selection(); });
  bare_resume({"iterations", "select-average"});
  o_.iterations = 3;
  o_.select_average = 0.5;
  auto older = open();
  ASSERT_FALSE(older.ok());
  EXPECT_EQ(older.error().message,
            "--resume: --select-average averages the selection's candidates: the resumed run has "
            "no selection rounds (--select-every 0)");
}

// The settings as a note gives them: the tolerance only under event-tstar, whose bound it is.
TEST(SelectionSettingsText, NamesTheFlagsThatApply) {
  TrainingOptions o;
  o.select_rule = SelectRule::kReward;
  o.select_thresholds = {0.4, 0.3};
  EXPECT_EQ(selection_settings_text(o), "--select-rule reward --select-thresholds 0.4,0.3");
  o.select_rule = SelectRule::kEventTstar;
  o.select_tolerance = {1.1, 1, 0};
  EXPECT_EQ(selection_settings_text(o),
            "--select-rule event-tstar --select-tolerance 1.1,1,0 --select-thresholds 0.4,0.3");
  o.select_average = 0.9;  // named only when the candidates are averaged
  EXPECT_EQ(selection_settings_text(o),
            "--select-rule event-tstar --select-tolerance 1.1,1,0 --select-thresholds 0.4,0.3 "
            "--select-average 0.9");
  EXPECT_EQ(dropped_features_text(o), "none");
  o.dropped_features = {"queue_fill", "last_delivered"};
  EXPECT_EQ(dropped_features_text(o), "queue_fill,last_delivered");
}

// A run without selection rounds whose checkpoint predates the dropped features' record is told
// which it goes on with, and nothing of a selection.
TEST_F(TrainingRunTest, AnOlderCheckpointWithoutSelectionNamesTheDroppedFeaturesOnly) {
  o_.dropped_features = {"queue_fill"};
  ASSERT_TRUE(train().ok()) << notes_;
  edit_checkpoint([](idl::TrainerCheckpoint& p) {
    ASSERT_EQ(p.run().select_every(), 0u);
    p.mutable_run()->clear_selection();
    p.mutable_run()->clear_dropped_features();
  });
  bare_resume({"iterations", "drop-features"});
  o_.iterations = 3;
  o_.dropped_features = {"queue_fill"};
  auto run = open();
  ASSERT_TRUE(run.ok()) << run.error().message;
  EXPECT_NE(notes_.find("predates recorded selection settings and dropped features: the run goes "
                        "on with --drop-features queue_fill (the flags as given here"),
            std::string::npos)
      << notes_;
  EXPECT_EQ(notes_.find("selection rounds"), std::string::npos) << notes_;
}

// No thresholds given means the one at 0.5, whichever way a run says so; dropped features are a
// set; a tolerance on a resumed reward-rule run is refused once the rule is known.
TEST_F(TrainingRunTest, AResumeComparesTheSelectionsSettingsByMeaning) {
  o_.select_every = 2;
  o_.select_first_seed = 900001;
  o_.select_last_seed = 900001;
  o_.dropped_features = {"queue_fill", "last_delivered"};
  ASSERT_TRUE(train().ok()) << notes_;  // select_thresholds empty: 0.5
  auto c = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c->proto().run().selection().thresholds_size(), 1);
  EXPECT_EQ(c->proto().run().selection().thresholds(0), 0.5);
  bare_resume({"iterations", "select-thresholds", "drop-features"});
  o_.iterations = 3;
  o_.select_thresholds = {0.5};
  o_.dropped_features = {"last_delivered", "queue_fill"};
  EXPECT_TRUE(open().ok());
  bare_resume({"iterations", "select-tolerance"});
  o_.iterations = 3;
  auto run = open();
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.error().message,
            "--resume: --select-tolerance is event-tstar's bound; the resumed run's --select-rule "
            "is reward");
}

// A checkpoint whose selection settings are out of bounds is refused as corrupt, naming them.
TEST(RunSettings, SelectionSettingsOutOfBoundsAreNamed) {
  idl::TrainerRunSettings r = default_run_settings();
  r.set_iterations(1);
  r.set_episodes_per_iteration(1);
  *r.mutable_learning() = learning_settings(MocpoOptions{});
  ASSERT_TRUE(check_run_settings(r).ok()) << check_run_settings(r).message();
  const std::vector<std::pair<std::function<void(idl::SelectionSettings&)>, std::string>> cases = {
      {[](auto& s) { s.set_rule("fastest"); },
       "selection: rule 'fastest' is neither reward nor event-tstar"},
      {[](auto& s) { s.set_tolerance_factor(0.5); },
       "selection: tolerance 0.5,1,0 not within [1, 10], [0, 1000], [0, 1]"},
      {[](auto& s) { s.set_tolerance_mean_excess(std::nan("")); },
       "selection: tolerance 1,1,nan not within [1, 10], [0, 1000], [0, 1]"},
      {[](auto& s) { s.add_thresholds(1.0); }, "selection: threshold 1 not in (0, 1)"},
      {[](auto& s) {
         s.add_thresholds(0.3);
         s.add_thresholds(0.3);
       },
       "selection: threshold 0.3 twice"},
      {[](auto& s) { s.set_average(-0.1); }, "selection: average -0.1 not within [0, 0.999]"},
  };
  for (const auto& [change, message] : cases) {
    idl::TrainerRunSettings bad = r;
    change(*bad.mutable_selection());
    const Status st = check_run_settings(bad);
    ASSERT_FALSE(st.ok()) << message;
    EXPECT_EQ(st.message(), message);
  }
}

// The learner's hyperparameters have no flags: a resumed run takes the checkpoint's, not this
// build's defaults.
TEST_F(TrainingRunTest, AResumeKeepsTheCheckpointsLearnerSettings) {
  ASSERT_TRUE(train().ok());
  auto c = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(c.ok());
  idl::TrainerCheckpoint p = c->proto();
  ASSERT_EQ(p.run().learning().entropy_coef(), MocpoOptions{}.entropy_coef);
  p.mutable_run()->mutable_learning()->set_entropy_coef(0.003);
  p.mutable_run()->mutable_learning()->mutable_actor_adam()->set_learning_rate(1e-5);
  p.set_checksum(checkpoint_checksum(p));
  ASSERT_TRUE(Checkpoint(p).save(dir_).ok());
  o_.iterations = 3;
  resume_with({"iterations"});
  auto run = open();
  ASSERT_TRUE(run.ok()) << run.error().message;
  EXPECT_EQ((*run)->learner().options().entropy_coef, 0.003);
  EXPECT_EQ((*run)->learner().options().actor_adam.learning_rate, 1e-5);
  EXPECT_EQ((*run)->learner().options().cost_scale, 1000.0);
}

// --drop-features: the trained gate never reads the named features (their first-layer columns
// stay zero through every update), the others it does; an unknown name is refused.
TEST_F(TrainingRunTest, DroppedFeaturesKeepZeroWeightsThroughTraining) {
  o_.dropped_features = {"last_delivered", "queue_fill"};
  ASSERT_TRUE(train().ok()) << notes_;
  auto policy = agent::GatePolicy::load((dir_ / "policy.pb").string());
  ASSERT_TRUE(policy.ok()) << policy.error().message;
  const agent::Mlp& actor = policy->actor();
  const int hidden = actor.shape().hidden;
  const auto& names = agent::feature_names(policy->feature_set());
  for (int f = 0; f < agent::kObservationSize; ++f) {
    const double norm = actor.parameters().segment(f * hidden, hidden).norm();
    if (names[f] == "last_delivered" || names[f] == "queue_fill")
      EXPECT_EQ(norm, 0.0) << names[f];
    else
      EXPECT_GT(norm, 0.0) << names[f];
  }
  fs::remove_all(dir_);
  o_.dropped_features = {"time_of_day"};
  auto bad = open();
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "--drop-features: feature set 3 has no feature 'time_of_day'");
}

// --train-with-news-fits: the episodes run the gate with the rule, the update learns from the
// network's decisions only, every file the run writes has the rule (the checkpoint's network
// does not), and a resume keeps it and refuses to switch it.
TEST_F(TrainingRunTest, TrainingWithTheNewsFitsRuleLearnsOnlyTheNetworksDecisions) {
  const TrainingOptions plain = o_;  // the fixture's run, without the rule
  o_.train_news_fits = true;
  o_.iterations = 1;
  o_.select_every = 1;
  o_.select_first_seed = 900001;
  o_.select_last_seed = 900002;
  auto run = open();
  ASSERT_TRUE(run.ok()) << run.error().message;
  CountingSource source((*run)->scenario(), (*run)->options().seed, (*run)->options().reward);
  ASSERT_TRUE((*run)->run(source).ok()) << notes_;
  EXPECT_TRUE(source.rule_policy);
  ASSERT_EQ(source.decisions.size(), 1u);
  // The SAR channel has room: the rule sends news often, and leaves the network decisions too.
  EXPECT_GT(source.by_rule[0], 0);
  EXPECT_LT(source.by_rule[0], source.decisions[0]);
  const auto rows = data_rows(dir_ / "training.csv");
  ASSERT_EQ(rows.size(), 1u);
  std::stringstream row(rows[0]);
  std::string field;
  for (int i = 0; i < 3; ++i) std::getline(row, field, ',');  // iteration, episodes, samples
  EXPECT_EQ(std::stoi(field), source.decisions[0] - source.by_rule[0]);
  for (const char* file : {"policy.pb", "best_policy.pb"}) {
    auto p = agent::GatePolicy::load((dir_ / file).string());
    ASSERT_TRUE(p.ok()) << file << ": " << p.error().message;
    EXPECT_TRUE(p->news_fits()) << file;
    EXPECT_FALSE(p->is_ensemble()) << file;
  }
  auto c = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_FALSE(c->proto().policy().news_fits()) << "the trained network, without the rule";
  EXPECT_NE(notes_.find("the gate has the news-fits rule (--train-with-news-fits)"),
            std::string::npos)
      << notes_;

  bare_resume({"iterations"});
  o_.iterations = 2;
  ASSERT_TRUE(train().ok()) << notes_;
  auto resumed = agent::GatePolicy::load((dir_ / "policy.pb").string());
  ASSERT_TRUE(resumed.ok());
  EXPECT_TRUE(resumed->news_fits()) << "a bare resume trains on with the rule";

  // A run trained without the rule cannot be resumed with it.
  fs::remove_all(dir_);
  o_ = plain;
  o_.iterations = 1;
  ASSERT_TRUE(train().ok()) << notes_;
  auto without = agent::GatePolicy::load((dir_ / "policy.pb").string());
  ASSERT_TRUE(without.ok());
  EXPECT_FALSE(without->news_fits());
  o_.train_news_fits = true;
  o_.iterations = 2;
  resume_with({"iterations", "train-with-news-fits"});
  auto refused = open();
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find(
                "--train-with-news-fits contradicts the checkpoint's training without the "
                "news-fits rule"),
            std::string::npos)
      << refused.error().message;
}

}  // namespace
}  // namespace tacc::trainer
