#include "trainer/training/episode_source.hpp"

#include <gtest/gtest.h>

namespace tacc::trainer {
namespace {

struct FakeCounters {
  int64_t decisions = 0, gaps = 0, repeats = 0, invalid = 0, missing = 0, episodes = 0;
};

// An actor-learner that hosts nothing: it records what it is asked and fails when told to.
struct FakeLearner {
  Status publish_policy(const agent::GatePolicy&, uint64_t version) {
    versions.push_back(version);
    if (refuse_policy) return Error::invalid_argument("policy version refused");
    return {};
  }
  Result<EpisodeOutcome> run_episode(uint64_t seed, int index, RewardKind) {
    if (static_cast<int>(seeds.size()) == fail_at) return Error::unavailable("agent 4 died");
    seeds.push_back(seed);
    if (stop_after && static_cast<int>(seeds.size()) == stop_after) *stop = true;
    EpisodeOutcome e;
    e.frames = index + 1;
    ++counters_.episodes;
    return e;
  }
  const FakeCounters& counters() const { return counters_; }

  std::vector<uint64_t> versions, seeds;
  bool refuse_policy = false;
  int fail_at = -1, stop_after = 0;
  std::atomic<bool>* stop = nullptr;
  FakeCounters counters_;
};

const agent::GatePolicy kPolicy = agent::GatePolicy::initial({agent::kObservationSize, 4, 1}, 1);

TEST(RemoteEpisodes, PublishesThePolicyThenRunsTheIterationsEpisodesInOrder) {
  std::atomic<bool> stop{false};
  auto owned = std::make_unique<FakeLearner>();
  FakeLearner& fake = *owned;
  RemoteEpisodes<FakeLearner> source(std::move(owned), 5, RewardKind::kEq3, &stop);
  std::vector<EpisodeOutcome> episodes(3);
  ASSERT_TRUE(source.run_iteration(kPolicy, 2, episodes).ok());
  EXPECT_EQ(fake.versions, std::vector<uint64_t>{3});
  EXPECT_EQ(fake.seeds,
            (std::vector<uint64_t>{training_episode_seed(5, 2, 0), training_episode_seed(5, 2, 1),
                                   training_episode_seed(5, 2, 2)}));
  for (int e = 0; e < 3; ++e) EXPECT_EQ(episodes[e].frames, e + 1);
}

TEST(RemoteEpisodes, AFailedEpisodeEndsTheIterationWithItsError) {
  auto owned = std::make_unique<FakeLearner>();
  owned->fail_at = 1;
  FakeLearner& fake = *owned;
  RemoteEpisodes<FakeLearner> source(std::move(owned), 5, RewardKind::kEq3, nullptr);
  std::vector<EpisodeOutcome> episodes(3);
  const Status st = source.run_iteration(kPolicy, 0, episodes);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, Code::kUnavailable);
  EXPECT_EQ(st.message(), "agent 4 died");
  EXPECT_EQ(fake.seeds.size(), 1u);
}

TEST(RemoteEpisodes, ARefusedPolicyRunsNoEpisode) {
  auto owned = std::make_unique<FakeLearner>();
  owned->refuse_policy = true;
  FakeLearner& fake = *owned;
  RemoteEpisodes<FakeLearner> source(std::move(owned), 5, RewardKind::kEq3, nullptr);
  std::vector<EpisodeOutcome> episodes(2);
  EXPECT_EQ(source.run_iteration(kPolicy, 0, episodes).message(), "policy version refused");
  EXPECT_TRUE(fake.seeds.empty());
}

TEST(RemoteEpisodes, AStopRequestAbandonsTheIterationAsInterrupted) {
  std::atomic<bool> stop{false};
  auto owned = std::make_unique<FakeLearner>();
  owned->stop_after = 1;
  owned->stop = &stop;
  FakeLearner& fake = *owned;
  RemoteEpisodes<FakeLearner> source(std::move(owned), 5, RewardKind::kEq3, &stop);
  std::vector<EpisodeOutcome> episodes(3);
  const Status st = source.run_iteration(kPolicy, 0, episodes);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, Code::kInterrupted);
  EXPECT_EQ(fake.seeds.size(), 1u);
}

TEST(RemoteEpisodes, ReportsTheDeploymentsCounters) {
  auto owned = std::make_unique<FakeLearner>();
  owned->counters_ = {120, 2, 3, 4, 5, 6};
  RemoteEpisodes<FakeLearner> source(std::move(owned), 5, RewardKind::kEq3, nullptr);
  const ExperienceLosses l = source.losses();
  EXPECT_EQ(l.gaps, 2);
  EXPECT_EQ(l.missing, 5);
  EXPECT_EQ(l.invalid, 4);
  EXPECT_EQ(source.progress_note(), "  experience gaps 2 missing 5");
  EXPECT_EQ(source.closing_note(),
            "experience over DDS: 120 decisions in 6 episodes; 2 gaps, 5 missing, 3 repeats, 4 "
            "invalid");
}

TEST(InProcessEpisodes, GivesTheEpisodesOfTheTrainingSeedsWhateverTheThreads) {
  auto file = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) +
                                        "/launch/scenarios/sar_10uav_20tasks.json");
  ASSERT_TRUE(file.ok());
  InProcessEpisodes one(*file, 7, 1, RewardKind::kConflicts),
      two(*file, 7, 2, RewardKind::kConflicts);
  std::vector<EpisodeOutcome> a(2), b(2);
  ASSERT_TRUE(one.run_iteration(kPolicy, 3, a).ok());
  ASSERT_TRUE(two.run_iteration(kPolicy, 3, b).ok());
  const auto expected =
      run_episode(*file, training_episode_seed(7, 3, 1), kPolicy, false, 1, RewardKind::kConflicts);
  for (const auto* v : {&a, &b}) {
    EXPECT_EQ((*v)[1].reward, expected.reward);
    EXPECT_EQ((*v)[1].decisions.size(), expected.decisions.size());
  }
  EXPECT_EQ(a[0].reward, b[0].reward);
  EXPECT_EQ(one.losses().gaps, 0);
  EXPECT_EQ(one.progress_note(), "");
  EXPECT_EQ(one.closing_note(), "");
}

}  // namespace
}  // namespace tacc::trainer
