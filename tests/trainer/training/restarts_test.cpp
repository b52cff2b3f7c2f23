#include "trainer/training/restarts.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "idl/policy.pb.h"
#include "trainer/training/run_files.hpp"

namespace tacc::trainer {
namespace {

namespace fs = std::filesystem;

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A CSV's rows as fields: its "#" lines skipped, the header first.
std::vector<std::vector<std::string>> csv_rows(const fs::path& p) {
  std::stringstream in(read_file(p));
  std::vector<std::vector<std::string>> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream l(line);
    for (std::string f; std::getline(l, f, ',');) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    out.push_back(fields);
  }
  return out;
}

// training.csv's rows without the clock fields (wall_s, decisions_per_s).
std::vector<std::string> curve(const fs::path& p) {
  auto rows = csv_rows(p);
  std::vector<std::string> out;
  if (rows.empty()) return out;
  const auto& header = rows.front();
  for (const auto& row : rows) {
    std::string kept;
    for (size_t i = 0; i < row.size() && i < header.size(); ++i)
      if (header[i] != "wall_s" && header[i] != "decisions_per_s") kept += row[i] + ",";
    out.push_back(kept);
  }
  return out;
}

class RestartsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tacc_restarts_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const fs::path family = dir_ / "family.json";
    std::ofstream(family) << R"({"agents": {"min": 3, "max": 6}, "tasks_per_agent": {"min": 1,
        "max": 2}, "side_m": {"min": 1500, "max": 2500}, "path_loss_exponent": {"min": 2,
        "max": 2.2}, "shadowing_sigma_db": {"min": 0, "max": 4}, "outage_p_good_to_bad":
        {"min": 0, "max": 0.01}, "interference_zones": {"min": 0, "max": 1}, "zone_radius_share":
        {"min": 0.1, "max": 0.2}, "zone_noise_rise_db": {"min": 0, "max": 10}, "obstacles":
        {"min": 0, "max": 1}, "obstacle_size_share": {"min": 0.1, "max": 0.2},
        "compute_frames_min": {"min": 1, "max": 1}, "compute_frames_span": {"min": 0, "max": 2},
        "slots_per_frame": {"min": 32, "max": 64}, "queue_capacity": {"min": 2, "max": 4},
        "episode_frames_base": 40, "episode_frames_per_agent": 5})";
    o_.scenario_path = family.string();
    o_.family = true;
    o_.out_dir = dir_ / "run";
    o_.iterations = 2;
    o_.episodes_per_iteration = 2;
    o_.cost_limit_bytes = 60;
    o_.reward = RewardKind::kConflictTime;
    o_.select_every = 1;
    o_.select_first_seed = 900001;
    o_.select_last_seed = 900003;
    o_.select_rule = SelectRule::kEventTstar;
    o_.select_thresholds = {0.5, 0.2};
    o_.select_tolerance = {1.1, 1, 0};
    o_.trained_by = "tacc_trainer --test";
    o_.seed = 2;
    o_.threads = 2;
    output_.note = [this](const std::string& s) { notes_ += s + "\n"; };
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The single run of `o` in process (as tacc_trainer without --restarts).
  Status single(const TrainingOptions& o) {
    auto run = TrainingRun::open(o, output_);
    if (!run) return run.error();
    InProcessEpisodes source((*run)->episode_scenarios(), (*run)->options().seed,
                             (*run)->options().threads, (*run)->options().reward);
    return (*run)->run(source);
  }

  fs::path dir_;
  TrainingOptions o_;
  // Two restarts delivered with --combine ensemble and `rule` (news_fits, or train_news_fits)
  // set: whether the run succeeded.
  bool run_ensemble(bool TrainingOptions::*rule) {
    TrainingOptions o = o_;
    o.ensemble = true;
    o.*rule = true;
    return run_restarts(o, 2, output_, nullptr).ok();
  }
  // DIR/best_policy.pb, checked to be an ensemble of the two restarts with the rule.
  idl::Policy delivered_ensemble() const {
    idl::Policy file;
    EXPECT_TRUE(file.ParseFromString(read_file(o_.out_dir / "best_policy.pb")));
    auto e = agent::GatePolicy::from_proto(file);
    EXPECT_TRUE(e.ok()) << (e.ok() ? "" : e.error().message);
    if (e.ok()) {
      EXPECT_EQ(e->ensemble_size(), 2);
      EXPECT_TRUE(e->news_fits());
    }
    return file;
  }

  TrainingOutput output_;
  std::string notes_;
};

TEST(RestartSeeds, AreBlocksOfKConsecutiveSeeds) {
  EXPECT_EQ(restart_seed(1, 1, 1), 1u);  // --restarts 1 is the single run
  EXPECT_EQ(restart_seed(1, 2, 1), 1u);
  EXPECT_EQ(restart_seed(1, 2, 2), 2u);
  EXPECT_EQ(restart_seed(2, 2, 1), 3u);
  EXPECT_EQ(restart_seed(3, 3, 3), 9u);
  EXPECT_EQ(restart_dir("/x", 4), fs::path("/x/restart_4"));
}

TEST_F(RestartsTest, TheFoldersCountFromOneAndAGapIsNamed) {
  EXPECT_EQ(*restarts_in(dir_ / "none"), 0);
  fs::create_directories(dir_ / "r" / "restart_1");
  fs::create_directories(dir_ / "r" / "restart_2");
  fs::create_directories(dir_ / "r" / "restart_x");  // not a restart's
  EXPECT_EQ(*restarts_in(dir_ / "r"), 2);
  fs::create_directories(dir_ / "r" / "restart_4");
  auto gap = restarts_in(dir_ / "r");
  ASSERT_FALSE(gap.ok());
  EXPECT_NE(gap.error().message.find("a gap (3 of restart_1..restart_4)"), std::string::npos)
      << gap.error().message;
}

TEST_F(RestartsTest, AResumeTakesTheCountFromTheFolderAndRefusesAnother) {
  EXPECT_EQ(*restarts_to_run(dir_ / "r", false, 3, true), 3);
  EXPECT_EQ(*restarts_to_run(dir_ / "r", true, 1, false), 1);  // a single run
  fs::create_directories(dir_ / "r" / "restart_1");
  fs::create_directories(dir_ / "r" / "restart_2");
  EXPECT_EQ(*restarts_to_run(dir_ / "r", true, 1, false), 2);
  EXPECT_EQ(*restarts_to_run(dir_ / "r", true, 2, true), 2);
  auto other = restarts_to_run(dir_ / "r", true, 3, true);
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.error().message.find("--restarts 3 contradicts"), std::string::npos);
  EXPECT_NE(other.error().message.find("holds 2 restarts"), std::string::npos);
  auto single_run = restarts_to_run(dir_ / "none", true, 2, true);
  ASSERT_FALSE(single_run.ok());
  EXPECT_NE(single_run.error().message.find("holds a single run"), std::string::npos);
}

TEST_F(RestartsTest, EachRestartIsTheSingleRunOfItsSeedAndTheBestIsKept) {
  ASSERT_TRUE(run_restarts(o_, 2, output_, nullptr).ok()) << notes_;
  const fs::path out = o_.out_dir;
  // Seed 2 with two restarts: seeds 3 and 4, each as a single run with that seed would train
  // (on one thread each here; a single run on two).
  for (int r = 1; r <= 2; ++r) {
    TrainingOptions alone = o_;
    alone.seed = restart_seed(2, 2, r);
    alone.out_dir = dir_ / ("alone_" + std::to_string(r));
    ASSERT_TRUE(single(alone).ok()) << notes_;
    EXPECT_EQ(curve(restart_dir(out, r) / "training.csv"), curve(alone.out_dir / "training.csv"));
    auto a = agent::GatePolicy::load((restart_dir(out, r) / "policy.pb").string());
    auto b = agent::GatePolicy::load((alone.out_dir / "policy.pb").string());
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(a->to_proto().actor().SerializeAsString(), b->to_proto().actor().SerializeAsString());
    EXPECT_EQ(read_file(restart_dir(out, r) / "selection_thresholds.csv"),
              read_file(alone.out_dir / "selection_thresholds.csv"));
    EXPECT_EQ(a->provenance().seed(), alone.seed);
    idl::Policy file;
    ASSERT_TRUE(file.ParseFromString(read_file(restart_dir(out, r) / "policy.pb")));
    EXPECT_NE(file.trained_by().find("(restart " + std::to_string(r) + " of 2: training seed " +
                                     std::to_string(alone.seed) + ")"),
              std::string::npos)
        << file.trained_by();
  }
  auto rows = csv_rows(out / "restarts.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].front(), "restart");
  EXPECT_EQ(rows[0].back(), "chosen");
  int chosen = 0, chosen_row = 0;
  for (int i = 1; i <= 2; ++i) {
    ASSERT_EQ(rows[i].size(), rows[0].size());
    EXPECT_EQ(rows[i][1], std::to_string(restart_seed(2, 2, i)));
    if (rows[i].back() == "1") ++chosen, chosen_row = i;
  }
  ASSERT_EQ(chosen, 1) << read_file(out / "restarts.csv");
  // The rule: one within the event gate's bound beats one beyond; among those within, the
  // cheapest. Both restarts' rows say which.
  const auto& c = rows[chosen_row];
  const auto& other = rows[3 - chosen_row];
  if (other[8] == "1") {
    EXPECT_EQ(c[8], "1");
    EXPECT_LE(std::stod(c[4]), std::stod(other[4]));
  }
  EXPECT_EQ(read_file(out / "best_policy.pb"),
            read_file(restart_dir(out, chosen_row) / "best_policy.pb"));
  EXPECT_NE(notes_.find("policy to use: " + (out / "best_policy.pb").string() + " (restart " +
                        std::to_string(chosen_row) + " of 2"),
            std::string::npos)
      << notes_;
  EXPECT_NE(notes_.find("restart 1: "), std::string::npos);

  // A resume goes on with both, each from its checkpoint, and judges them again.
  TrainingOptions again = o_;
  again.resume = true;
  again.iterations = 3;
  again.given_flags = {"iterations"};
  ASSERT_TRUE(run_restarts(again, 2, output_, nullptr).ok()) << notes_;
  for (int r = 1; r <= 2; ++r)
    EXPECT_EQ(csv_rows(restart_dir(out, r) / "training.csv").size(), 4u);  // header + 3
  EXPECT_EQ(csv_rows(out / "restarts.csv").size(), 3u);

  // A fresh run into the folder is refused, restarts or not, and --force clears every restart.
  auto claimed = claim_run_folder(out, false);
  ASSERT_FALSE(claimed.ok());
  EXPECT_NE(claimed.error().message.find("restart_1, restart_2"), std::string::npos)
      << claimed.error().message;
  EXPECT_FALSE(run_restarts(o_, 2, output_, nullptr).ok());
  TrainingOptions forced = o_;
  forced.force = true;
  forced.iterations = 1;
  ASSERT_TRUE(claim_run_folder(out, true).ok());
  EXPECT_FALSE(fs::exists(restart_dir(out, 1)));
  EXPECT_FALSE(fs::exists(out / "restarts.csv"));
  ASSERT_TRUE(run_restarts(forced, 2, output_, nullptr).ok()) << notes_;
  EXPECT_EQ(csv_rows(restart_dir(out, 2) / "training.csv").size(), 2u);
}

// --combine ensemble --news-fits: DIR/best_policy.pb is the ensemble of every restart's selected
// policy, each kept verbatim, with the rule; a resume keeps that delivery and refuses another.
TEST_F(RestartsTest, AnEnsembleOfEveryRestartIsDeliveredWhenAsked) {
  ASSERT_TRUE(run_ensemble(&TrainingOptions::news_fits)) << notes_;
  const fs::path out = o_.out_dir;
  auto rows = csv_rows(out / "restarts.csv");
  ASSERT_EQ(rows.size(), 3u);
  for (int i = 1; i <= 2; ++i) {
    ASSERT_FALSE(rows[i][2].empty()) << "restart " << i << " kept no policy";
    EXPECT_EQ(rows[i].back(), "1") << "every member is chosen";
  }
  auto check_delivered = [&] {
    const idl::Policy file = delivered_ensemble();
    EXPECT_EQ(file.trained_by(), "tacc_trainer --test");
    ASSERT_EQ(file.members_size(), 2);
    for (int r = 1; r <= 2; ++r)
      EXPECT_EQ(file.members(r - 1).SerializeAsString(),
                read_file(restart_dir(out, r) / "best_policy.pb"))
          << r;
  };
  check_delivered();
  EXPECT_NE(notes_.find("(the ensemble of restarts 1, 2 of 2, with the news-fits rule: t* "),
            std::string::npos)
      << notes_;

  TrainingOptions again = o_;  // neither flag: the checkpoints' delivery
  again.resume = true;
  again.iterations = 3;
  again.given_flags = {"iterations"};
  ASSERT_TRUE(run_restarts(again, 2, output_, nullptr).ok()) << notes_;
  check_delivered();
  again.given_flags = {"iterations", "combine"};
  auto refused = run_restarts(again, 2, output_, nullptr);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("--combine best contradicts the checkpoint's ensemble"),
            std::string::npos)
      << refused.message();
}

// --train-with-news-fits --combine ensemble: every restart's files have the rule; the ensemble's
// members are their networks without it (a member is one network), and the delivered file has it.
TEST_F(RestartsTest, AnEnsembleOfRestartsTrainedWithTheRuleHasTheRuleOnce) {
  ASSERT_TRUE(run_ensemble(&TrainingOptions::train_news_fits)) << notes_;
  const fs::path out = o_.out_dir;
  const idl::Policy file = delivered_ensemble();
  ASSERT_EQ(file.members_size(), 2);
  for (int r = 1; r <= 2; ++r) {
    idl::Policy own;
    ASSERT_TRUE(own.ParseFromString(read_file(restart_dir(out, r) / "best_policy.pb")));
    EXPECT_TRUE(own.news_fits()) << r;
    const idl::Policy& m = file.members(r - 1);
    EXPECT_EQ(m.format_version(), agent::kPolicyFormatVersion) << r;
    EXPECT_FALSE(m.news_fits()) << r;
    EXPECT_EQ(m.actor().SerializeAsString(), own.actor().SerializeAsString()) << r;
    EXPECT_EQ(m.version(), own.version()) << r;
  }
  EXPECT_NE(notes_.find("(the ensemble of restarts 1, 2 of 2, with the news-fits rule it was "
                        "trained with: t* "),
            std::string::npos)
      << notes_;
}

TEST_F(RestartsTest, ARestartKilledBeforeItsFirstCheckpointStartsAfreshOnResume) {
  ASSERT_TRUE(run_restarts(o_, 2, output_, nullptr).ok()) << notes_;
  const auto trained = curve(restart_dir(o_.out_dir, 2) / "training.csv");
  fs::remove_all(restart_dir(o_.out_dir, 2));
  fs::create_directories(restart_dir(o_.out_dir, 2));
  std::ofstream(restart_dir(o_.out_dir, 2) / "training.csv") << "half a run\n";
  // A bare --resume: the settings come from restart 1's checkpoint, for restart 2 too.
  TrainingOptions bare;
  bare.out_dir = o_.out_dir;
  bare.resume = true;
  bare.trained_by = o_.trained_by;
  notes_.clear();
  ASSERT_TRUE(run_restarts(bare, 2, output_, nullptr).ok()) << notes_;
  EXPECT_NE(notes_.find("restart 2: no checkpoint yet, starts afresh"), std::string::npos)
      << notes_;
  EXPECT_EQ(curve(restart_dir(o_.out_dir, 2) / "training.csv"), trained);

  for (int r = 1; r <= 2; ++r) fs::remove(restart_dir(o_.out_dir, r) / "checkpoint.pb");
  auto nothing = run_restarts(bare, 2, output_, nullptr);
  ASSERT_FALSE(nothing.ok());
  EXPECT_NE(nothing.error().message.find("no restart has a checkpoint yet"), std::string::npos)
      << nothing.error().message;
}

TEST_F(RestartsTest, ACountOutOfRangeIsRefused) {
  EXPECT_FALSE(run_restarts(o_, 1, output_, nullptr).ok());
  EXPECT_FALSE(run_restarts(o_, kMaxRestarts + 1, output_, nullptr).ok());
  EXPECT_FALSE(fs::exists(o_.out_dir));
}

}  // namespace
}  // namespace tacc::trainer
