#include "trainer/training/checkpoint.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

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

}  // namespace
}  // namespace tacc::trainer
