#include "trainer/training/checkpoint.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>

#include "trainer/training/run_settings.hpp"

namespace tacc::trainer {
namespace {

namespace fs = std::filesystem;

class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tacc_checkpoint_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static MocpoOptions options(uint64_t seed, Algorithm algorithm = Algorithm::kMocpo) {
    MocpoOptions o;
    o.seed = seed;
    o.algorithm = algorithm;
    return o;
  }
  static CheckpointRun run() {
    CheckpointRun r;
    r.seed = 11;
    r.aggregation = Aggregation::kPad;
    r.cost_limit_kb = 0.04;
    r.reward = "conflicts";
    return r;
  }
  std::string bytes() const {
    std::ifstream in(dir_ / "checkpoint.pb", std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  void write(const std::string& b) const {
    std::ofstream(dir_ / "checkpoint.pb", std::ios::binary | std::ios::trunc) << b;
  }

  fs::path dir_;
};

// Every --reward a run can be trained with is one its checkpoint can be resumed with (a run with
// conflict-share or conflict-time, the shipped general gates' reward, was refused as corrupt).
TEST_F(CheckpointTest, EveryRewardOfTheTrainerIsReadBack) {
  for (const char* reward : {"eq3", "conflicts", "conflict-share", "conflict-time"}) {
    Mocpo trained(options(3));
    CheckpointRun r = run();
    r.reward = reward;
    ASSERT_TRUE(Checkpoint::of(trained, 2, r, "tacc_trainer --test").save(dir_).ok()) << reward;
    auto loaded = Checkpoint::load(dir_ / "checkpoint.pb");
    ASSERT_TRUE(loaded.ok()) << reward << ": " << loaded.error().message;
    EXPECT_EQ(loaded->proto().reward(), reward);
  }
}

TEST_F(CheckpointTest, RoundTripRestoresEveryNetworkAndLambdaWithItsIntegral) {
  Mocpo trained(options(3));
  trained.set_lambda_state(0.7, 0.5);
  ASSERT_TRUE(Checkpoint::of(trained, 7, run(), "tacc_trainer --test").save(dir_).ok());
  EXPECT_FALSE(fs::exists(dir_ / "checkpoint.pb.tmp"));

  auto loaded = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->iteration(), 7);
  EXPECT_EQ(loaded->cost_limit_kb(), 0.04);
  EXPECT_EQ(loaded->proto().seed(), 11u);
  EXPECT_EQ(loaded->proto().aggregation(), "pad");
  EXPECT_EQ(loaded->proto().reward(), "conflicts");
  EXPECT_EQ(loaded->proto().algorithm(), "mocpo");
  EXPECT_EQ(loaded->proto().policy().trained_by(), "tacc_trainer --test");

  Mocpo fresh(options(99));  // other initial weights
  ASSERT_NE(fresh.critic().parameters(), trained.critic().parameters());
  ASSERT_TRUE(loaded->restore(fresh).ok());
  EXPECT_EQ(fresh.policy().actor().parameters(), trained.policy().actor().parameters());
  EXPECT_EQ(fresh.critic().parameters(), trained.critic().parameters());
  EXPECT_EQ(fresh.penalty().parameters(), trained.penalty().parameters());
  EXPECT_EQ(fresh.lambda(), 0.7);
  EXPECT_EQ(fresh.lambda_integral(), 0.5);
}

TEST_F(CheckpointTest, AnOlderCheckpointWithoutTheIntegralRestoresLambdaAsTheIntegral) {
  Mocpo trained(options(3));
  trained.set_lambda_state(0.7, 0.5);
  idl::TrainerCheckpoint c = Checkpoint::of(trained, 2, run(), "").proto();
  c.clear_lambda_integral();
  c.set_checksum(checkpoint_checksum(c));
  ASSERT_TRUE(Checkpoint(c).save(dir_).ok());
  auto loaded = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  Mocpo fresh(options(3));
  ASSERT_TRUE(loaded->restore(fresh).ok());
  EXPECT_EQ(fresh.lambda(), 0.7);
  EXPECT_EQ(fresh.lambda_integral(), 0.7);
}

TEST_F(CheckpointTest, AMissingCheckpointIsNotFound) {
  auto loaded = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error().code, Code::kNotFound);
  EXPECT_NE(loaded.error().message.find("checkpoint.pb\" missing or unreadable"), std::string::npos)
      << loaded.error().message;
}

TEST_F(CheckpointTest, AChangedFieldFailsTheChecksum) {
  Mocpo trained(options(3));
  idl::TrainerCheckpoint c = Checkpoint::of(trained, 4, run(), "").proto();
  c.set_iteration(40);  // the checksum is of iteration 4
  ASSERT_TRUE(Checkpoint(c).save(dir_).ok());
  auto loaded = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error().code, Code::kCorruption);
  EXPECT_NE(loaded.error().message.find(": checksum mismatch (corrupted)"), std::string::npos)
      << loaded.error().message;
}

TEST_F(CheckpointTest, FlippedBytesAnywhereAreRefusedAsCorruption) {
  Mocpo trained(options(3));
  ASSERT_TRUE(Checkpoint::of(trained, 4, run(), "").save(dir_).ok());
  const std::string good = bytes();
  for (size_t at : {size_t{5}, good.size() / 3, good.size() / 2, good.size() - 3}) {
    std::string bad = good;
    bad[at] ^= 0x5A;
    write(bad);
    auto loaded = Checkpoint::load(dir_ / "checkpoint.pb");
    ASSERT_FALSE(loaded.ok()) << "byte " << at;
    EXPECT_EQ(loaded.error().code, Code::kCorruption) << "byte " << at;
  }
}

TEST_F(CheckpointTest, ATruncatedCheckpointIsRefusedAsCorruption) {
  Mocpo trained(options(3));
  ASSERT_TRUE(Checkpoint::of(trained, 4, run(), "").save(dir_).ok());
  const std::string good = bytes();
  for (size_t keep : {size_t{0}, size_t{1}, good.size() / 2, good.size() - 1}) {
    write(good.substr(0, keep));
    auto loaded = Checkpoint::load(dir_ / "checkpoint.pb");
    ASSERT_FALSE(loaded.ok()) << keep << " bytes kept";
    EXPECT_EQ(loaded.error().code, Code::kCorruption) << keep << " bytes kept";
  }
}

TEST_F(CheckpointTest, ACheckpointOfAnotherAlgorithmIsRefused) {
  Mocpo hatrpo(options(3, Algorithm::kHatrpo));
  ASSERT_TRUE(Checkpoint::of(hatrpo, 4, run(), "").save(dir_).ok());
  auto loaded = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  Mocpo mocpo(options(3));
  const Status st = loaded->restore(mocpo);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, Code::kInvalidArgument);
  EXPECT_EQ(st.message(), "the checkpoint was trained with --algorithm hatrpo");
}

TEST_F(CheckpointTest, ACriticOfAnotherShapeIsRefusedAsCorruption) {
  MocpoOptions wide = options(3);
  wide.critic.hidden = 16;
  Mocpo other(wide);
  auto c = Checkpoint::of(other, 4, run(), "");
  Mocpo mocpo(options(3));
  const Status st = c.restore(mocpo);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, Code::kCorruption);
  EXPECT_EQ(st.message(), "critic: network shape differs from this trainer's");
}

TEST_F(CheckpointTest, SavingIntoAMissingDirectoryIsAnIoError) {
  Mocpo trained(options(3));
  const Status st = Checkpoint::of(trained, 1, run(), "").save(dir_ / "no" / "such");
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, Code::kIoError);
}

// A checkpoint with `edit` applied and its checksum recomputed: the checks past the checksum.
// A run whose selection rounds judge an average (--select-every 5 --select-average 0.9).
void averaging(idl::TrainerCheckpoint& c) {
  c.mutable_run()->set_select_every(5);
  c.mutable_run()->set_select_first_seed(1);
  c.mutable_run()->set_select_last_seed(2);
  c.mutable_run()->mutable_selection()->set_average(0.9);
}

Result<Checkpoint> parse_edited(const std::function<void(idl::TrainerCheckpoint&)>& edit) {
  Mocpo trained(MocpoOptions{});
  CheckpointRun run;
  run.settings.set_iterations(10);
  run.settings.set_episodes_per_iteration(4);
  idl::TrainerCheckpoint c = Checkpoint::of(trained, 4, run, "").proto();
  edit(c);
  c.set_checksum(checkpoint_checksum(c));
  return Checkpoint::parse(c.SerializeAsString(), "ckpt");
}

TEST(CheckpointParse, AnIterationCountFrom2To31OnIsRefusedNotReadNegative) {
  for (uint32_t it : {uint32_t{1} << 31, uint32_t{4294967295u}, uint32_t{1'000'001}}) {
    auto c = parse_edited([it](idl::TrainerCheckpoint& p) { p.set_iteration(it); });
    ASSERT_FALSE(c.ok()) << it;
    EXPECT_EQ(c.error().code, Code::kCorruption);
    EXPECT_EQ(c.error().message, "ckpt: iteration " + std::to_string(it) + " beyond 1000000");
  }
  auto most = parse_edited([](idl::TrainerCheckpoint& p) { p.set_iteration(1'000'000); });
  ASSERT_TRUE(most.ok()) << most.error().message;
  EXPECT_EQ(most->iteration(), 1'000'000);
}

TEST(CheckpointParse, EveryCountShapeAndNumberIsChecked) {
  const std::vector<std::pair<std::function<void(idl::TrainerCheckpoint&)>, std::string>> cases = {
      {[](auto& c) { c.mutable_critic()->add_parameters(0.5); },
       "ckpt: critic: has 5058 parameters, its shape needs 5057"},
      {[](auto& c) { c.mutable_penalty()->set_hidden(100000); },
       "ckpt: penalty: shape 12x100000x2 out of bounds"},
      {[](auto& c) { c.mutable_critic()->set_parameters(3, std::nan("")); },
       "ckpt: critic: non-finite parameter"},
      {[](auto& c) { c.mutable_policy()->mutable_actor()->set_layers(9); },
       "ckpt: policy refused: checksum mismatch (corrupted or edited file)"},
      {[](auto& c) {
         idl::Policy& p = *c.mutable_policy();
         p.set_format_version(2);
         p.set_news_fits(true);
         p.set_checksum(agent::policy_checksum(p));
       },
       "ckpt: policy: an ensemble or a policy with the news-fits rule, which the trainer does not "
       "train (format_version 2)"},
      {[](auto& c) { c.set_lambda(std::numeric_limits<double>::infinity()); },
       "ckpt: lambda inf not finite and >= 0"},
      {[](auto& c) { c.set_cost_limit(-1); }, "ckpt: cost_limit not finite and >= 0"},
      {[](auto& c) { c.set_aggregation("mix"); }, "ckpt: aggregation 'mix' unknown"},
      {[](auto& c) { c.set_reward("wins"); }, "ckpt: reward 'wins' unknown"},
      {[](auto& c) { c.set_algorithm("dqn"); }, "ckpt: algorithm 'dqn' unknown"},
      {[](auto& c) { c.mutable_run()->set_episodes_per_iteration(65); },
       "ckpt: run: episodes_per_iteration 65 not within 1..64"},
      {[](auto& c) { c.mutable_run()->set_iterations(0); },
       "ckpt: run: iterations 0 not within 1..1000000"},
      {[](auto& c) {
         c.mutable_run()->set_select_every(2);
         c.mutable_run()->set_select_first_seed(9);
         c.mutable_run()->set_select_last_seed(1);
       },
       "ckpt: run: select seeds 9-1 not a range of 1..1000 seeds"},
      {[](auto& c) { c.mutable_run()->mutable_learning()->set_epochs(0); },
       "ckpt: run: learning: epochs not within 1..1000"},
      {[](auto& c) { c.mutable_run()->mutable_learning()->set_gamma(std::nan("")); },
       "ckpt: run: learning: a non-finite setting"},
      {[](auto& c) { c.mutable_run()->mutable_learning()->set_episode_weights(2); },
       "ckpt: run: learning: episode_weights 2 is neither 0 (decisions) nor 1 (episodes)"},
      {[](auto& c) {
         c.mutable_selection()->set_has_best(true);
         c.mutable_selection()->set_best_iteration(5);  // after the checkpoint's 4
         *c.mutable_selection()->mutable_best_policy() = c.policy();
       },
       "ckpt: selection: best_iteration 5 not within 1..4"},
      {[](auto& c) {
         c.mutable_selection()->set_has_best(true);
         c.mutable_selection()->set_best_iteration(4);
       },
       "ckpt: selection: best_policy: policy refused: format_version 0, this build reads 1 and 2"},
      {[](auto& c) { c.mutable_learner()->mutable_critic()->add_first_moment(0.0); },
       "ckpt: learner: critic: moments of 5058 and 5057 values for 5057 parameters"},
      {[](auto& c) { c.mutable_learner()->mutable_actor()->set_first_moment(2, std::nan("")); },
       "ckpt: learner: actor: a non-finite first moment"},
      {[](auto& c) { c.mutable_learner()->mutable_penalty()->set_second_moment(0, -1e-9); },
       "ckpt: learner: penalty: a second moment not finite and >= 0"},
      {[](auto& c) { c.mutable_learner()->mutable_actor()->set_steps(1ull << 40); },
       "ckpt: learner: actor: steps 1099511627776 out of range"},
      {[](auto& c) { c.mutable_learner()->mutable_rng_state()->RemoveLast(); },
       "ckpt: learner: rng_state must be 4 words, not all 0"},
      {[](auto& c) {
         for (int i = 0; i < 4; ++i) c.mutable_learner()->set_rng_state(i, 0);
       },
       "ckpt: learner: rng_state must be 4 words, not all 0"},
      {[](auto& c) {
         averaging(c);
         for (int i = 0; i < 3; ++i) c.add_selection_average(0.1);
       },
       "ckpt: selection_average: 3 weights for a gate of 1505"},
      {[](auto& c) {
         averaging(c);
         *c.mutable_selection_average() = c.policy().actor().parameters();
         c.set_selection_average(7, std::nan(""));
       },
       "ckpt: selection_average: a weight not finite and within +-1e6"},
      {[](auto& c) {
         averaging(c);
         *c.mutable_selection_average() = c.policy().actor().parameters();
         c.set_selection_average(0, -2e6);
       },
       "ckpt: selection_average: a weight not finite and within +-1e6"},
      {[](auto& c) { *c.mutable_selection_average() = c.policy().actor().parameters(); },
       "ckpt: selection_average: an average without a recorded decay (the run's selection "
       "average is 0 or unrecorded)"},
      {[](auto& c) { c.mutable_run()->mutable_selection()->set_average(1.0); },
       "ckpt: run: selection: average 1 not within [0, 0.999]"},
      {[](auto& c) { c.mutable_run()->mutable_selection()->set_average(0.5); },
       "ckpt: run: selection: average 0.5 without selection rounds (select_every 0)"},
  };
  for (const auto& [edit, message] : cases) {
    auto c = parse_edited(edit);
    ASSERT_FALSE(c.ok()) << message;
    EXPECT_EQ(c.error().code, Code::kCorruption) << message;
    EXPECT_EQ(c.error().message, message);
  }
  EXPECT_TRUE(parse_edited([](auto&) {}).ok());
  EXPECT_TRUE(parse_edited([](auto& c) {
                averaging(c);
                *c.mutable_selection_average() = c.policy().actor().parameters();
              }).ok());
}

TEST(CheckpointParse, BytesBeyondTheSizeLimitAreRefusedUnread) {
  const std::string big(kMaxCheckpointBytes + 1, '\0');
  auto c = Checkpoint::parse(big, "big");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().code, Code::kCorruption);
  EXPECT_EQ(c.error().message, "big: larger than 16777216 bytes (not a checkpoint)");
}

TEST_F(CheckpointTest, AnEndlessFileIsReadOnlyUpToTheLimit) {
  auto c = Checkpoint::load("/dev/zero");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().code, Code::kCorruption);
  EXPECT_NE(c.error().message.find("larger than"), std::string::npos) << c.error().message;
}

TEST_F(CheckpointTest, TheRunSettingsAndTheSelectionRoundTrip) {
  MocpoOptions o = options(3);
  o.entropy_coef = 0.003;
  o.actor_adam.learning_rate = 1e-4;
  o.baseline.max_kl = 0.02;
  Mocpo trained(o);
  CheckpointRun r = run();
  TrainingOptions t;
  t.episodes_per_iteration = 3;
  t.constrained = false;
  t.select_every = 5;
  t.select_first_seed = 7;
  t.select_last_seed = 9;
  t.iterations = 40;
  t.select_average = 0.5;
  r.settings = run_settings(t, "/s.json", "abcd");
  r.selection.set_has_best(true);
  r.selection.set_best_iteration(5);
  r.selection.set_best_reward(-2.5);
  *r.selection.mutable_best_policy() = trained.policy().to_proto(5, "x");
  const Eigen::VectorXd average = 0.5 * trained.policy().actor().parameters();
  r.selection_average.assign(average.data(), average.data() + average.size());
  ASSERT_TRUE(Checkpoint::of(trained, 7, r, "").save(dir_).ok());
  auto loaded = Checkpoint::load(dir_ / "checkpoint.pb");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const auto& run = loaded->proto().run();
  EXPECT_EQ(run.scenario_file(), "/s.json");
  EXPECT_EQ(run.scenario_digest(), "abcd");
  EXPECT_EQ(run.episodes_per_iteration(), 3u);
  EXPECT_FALSE(run.constrained());
  EXPECT_EQ(run.select_every(), 5u);
  EXPECT_EQ(run.select_first_seed(), 7u);
  EXPECT_EQ(run.select_last_seed(), 9u);
  EXPECT_EQ(run.iterations(), 40u);
  MocpoOptions back;
  apply_learning_settings(run.learning(), back);
  EXPECT_EQ(back.entropy_coef, 0.003);
  EXPECT_EQ(back.actor_adam.learning_rate, 1e-4);
  EXPECT_EQ(back.baseline.max_kl, 0.02);
  EXPECT_EQ(loaded->proto().selection().best_iteration(), 5u);
  EXPECT_EQ(loaded->proto().selection().best_reward(), -2.5);
  EXPECT_EQ(std::vector<double>(loaded->proto().selection_average().begin(),
                                loaded->proto().selection_average().end()),
            r.selection_average);
}

// 600 hostile variants of a real checkpoint (seeded: bit flips, cuts, splices, bytes appended)
// are refused as corruption, none crashes or is half-read.
TEST_F(CheckpointTest, HostileVariantsAreRefusedCleanly) {
  Mocpo trained(options(3));
  CheckpointRun r = run();
  r.selection.set_has_best(true);
  r.selection.set_best_iteration(2);
  *r.selection.mutable_best_policy() = trained.policy().to_proto(2, "x");
  const std::string good = Checkpoint::of(trained, 4, r, "").proto().SerializeAsString();
  std::mt19937_64 rng(20261216);
  int refused = 0;
  for (int i = 0; i < 600; ++i) {
    std::string bad = good;
    const size_t at = rng() % bad.size();
    switch (i % 4) {
      case 0: bad[at] = static_cast<char>(bad[at] ^ (1 << (rng() % 8))); break;
      case 1: bad.resize(at); break;
      case 2: {  // a rotation by 1..size-1 bytes: never the file itself
        const size_t by = 1 + at % (bad.size() - 1);
        bad = bad.substr(by) + bad.substr(0, by);
        break;
      }
      default: bad += std::string(1 + rng() % 64, static_cast<char>(rng())); break;
    }
    auto c = Checkpoint::parse(bad, "variant");
    if (!c.ok()) {
      EXPECT_EQ(c.error().code, Code::kCorruption) << i;
      ++refused;
    }
  }
  EXPECT_EQ(refused, 600);
  EXPECT_TRUE(Checkpoint::parse(good, "good").ok());
}

}  // namespace
}  // namespace tacc::trainer
