#include "trainer/training/episode_source.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <latch>
#include <sstream>
#include <system_error>
#include <thread>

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
    if (before_episode) before_episode();
    if (static_cast<int>(seeds.size()) == fail_at) return Error::unavailable("agent 4 died");
    seeds.push_back(seed);
    indices.push_back(index);
    if (stop_after && static_cast<int>(seeds.size()) == stop_after) *stop = true;
    EpisodeOutcome e;
    e.frames = index + 1;
    ++counters_.episodes;
    return e;
  }
  const FakeCounters& counters() const { return counters_; }
  int domain() const { return domain_; }

  std::vector<uint64_t> versions, seeds;
  std::vector<int> indices;
  bool refuse_policy = false;
  int fail_at = -1, stop_after = 0;
  std::atomic<bool>* stop = nullptr;
  std::function<void()> before_episode;  // called first in every run_episode
  FakeCounters counters_;
  int domain_ = 0;
};

// K fake swarms, and pointers to them.
std::vector<std::unique_ptr<FakeLearner>> fake_swarms(int k, std::vector<FakeLearner*>& view) {
  std::vector<std::unique_ptr<FakeLearner>> out;
  for (int s = 0; s < k; ++s) {
    out.push_back(std::make_unique<FakeLearner>());
    out.back()->domain_ = 40 + s;
    view.push_back(out.back().get());
  }
  return out;
}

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

TEST(RemoteEpisodes, SwarmsGetEveryPolicyAndEpisodeEModKWithItsSeedAndIndex) {
  std::vector<FakeLearner*> f;
  RemoteEpisodes<FakeLearner> source(fake_swarms(3, f), 5, RewardKind::kEq3, nullptr);
  EXPECT_EQ(source.swarms(), 3);
  std::vector<EpisodeOutcome> episodes(7);
  ASSERT_TRUE(source.run_iteration(kPolicy, 4, episodes).ok());
  for (int s = 0; s < 3; ++s) {
    EXPECT_EQ(f[s]->versions, std::vector<uint64_t>{5}) << s;
    std::vector<uint64_t> seeds;
    std::vector<int> indices;
    for (int e = s; e < 7; e += 3) {
      seeds.push_back(training_episode_seed(5, 4, e));
      indices.push_back(e);
    }
    EXPECT_EQ(f[s]->seeds, seeds) << s;  // in order within a swarm
    EXPECT_EQ(f[s]->indices, indices) << s;
  }
  for (int e = 0; e < 7; ++e) EXPECT_EQ(episodes[e].frames, e + 1);  // each in its place
}

// Swarm 0's first episode lasts until swarm 1's thread has failed and ended: swarm 0 then runs
// no other episode (episodes 2 and 4 were its). Swarm 1 starts only once swarm 0 is in that
// episode (on a loaded machine swarm 1 could otherwise fail before swarm 0 began at all).
TEST(RemoteEpisodes, AFailedSwarmIsNamedAndStopsTheIteration) {
  std::vector<FakeLearner*> f;
  auto swarms = fake_swarms(2, f);
  swarms[1]->fail_at = 0;
  std::latch swarm0_in(1), swarm1_done(1);
  swarms[0]->before_episode = [&swarm0_in, &swarm1_done, first = true]() mutable {
    if (first) swarm0_in.count_down();
    first = false;
    swarm1_done.wait();
  };
  RemoteEpisodes<FakeLearner> source(std::move(swarms), 5, RewardKind::kEq3, nullptr);
  source.set_thread_starter([&swarm0_in, &swarm1_done](int s, std::function<void()> work) {
    if (s == 0) return std::thread(std::move(work));
    return std::thread([work = std::move(work), &swarm0_in, &swarm1_done] {
      swarm0_in.wait();
      work();
      swarm1_done.count_down();
    });
  });
  std::vector<EpisodeOutcome> episodes(6);
  const Status st = source.run_iteration(kPolicy, 0, episodes);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, Code::kUnavailable);
  EXPECT_EQ(st.message(), "swarm 1: agent 4 died");
  EXPECT_TRUE(f[1]->seeds.empty());
  EXPECT_EQ(f[0]->indices, std::vector<int>{0});
}

// A swarm's thread that cannot start (std::thread throws std::system_error at the user's thread
// limit): the swarm started before it is joined and the iteration fails, naming the swarm.
TEST(RemoteEpisodes, ASwarmThreadThatCannotStartFailsTheIterationAfterJoiningTheOthers) {
  std::vector<FakeLearner*> f;
  auto swarms = fake_swarms(3, f);
  std::latch in_episode(1), refused(1);  // swarm 0 is in its first episode; swarm 1 refused
  swarms[0]->before_episode = [&in_episode, &refused, first = true]() mutable {
    if (!first) return;
    first = false;
    in_episode.count_down();
    refused.wait();
  };
  RemoteEpisodes<FakeLearner> source(std::move(swarms), 5, RewardKind::kEq3, nullptr);
  source.set_thread_starter([&in_episode, &refused](int s, std::function<void()> work) {
    if (s == 0) return std::thread(std::move(work));
    in_episode.wait();
    refused.count_down();
    throw std::system_error(std::make_error_code(std::errc::resource_unavailable_try_again),
                            "thread");
  });
  std::vector<EpisodeOutcome> episodes(6);
  const Status st = source.run_iteration(kPolicy, 0, episodes);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, Code::kUnavailable);
  EXPECT_EQ(exit_code(st.error()), 1);
  EXPECT_EQ(st.message().rfind("swarm 1: cannot start its thread: thread: ", 0), 0u)
      << st.message();
  EXPECT_FALSE(f[0]->indices.empty());  // it had started, and was joined
  EXPECT_TRUE(f[1]->seeds.empty());
  EXPECT_TRUE(f[2]->seeds.empty());
}

TEST(RemoteEpisodes, ARefusedPolicyOnAnySwarmRunsNoEpisode) {
  std::vector<FakeLearner*> f;
  auto swarms = fake_swarms(2, f);
  swarms[1]->refuse_policy = true;
  RemoteEpisodes<FakeLearner> source(std::move(swarms), 5, RewardKind::kEq3, nullptr);
  std::vector<EpisodeOutcome> episodes(2);
  EXPECT_EQ(source.run_iteration(kPolicy, 0, episodes).message(),
            "swarm 1: policy version refused");
  EXPECT_TRUE(f[0]->seeds.empty());
  EXPECT_TRUE(f[1]->seeds.empty());
}

TEST(RemoteEpisodes, CountersAreSummedAndReportedPerSwarm) {
  std::vector<FakeLearner*> f;
  auto swarms = fake_swarms(2, f);
  swarms[0]->counters_ = {120, 2, 3, 4, 5, 6};
  swarms[1]->counters_ = {80, 1, 0, 1, 0, 4};
  RemoteEpisodes<FakeLearner> source(std::move(swarms), 5, RewardKind::kEq3, nullptr);
  const ExperienceLosses l = source.losses();
  EXPECT_EQ(l.gaps, 3);
  EXPECT_EQ(l.missing, 5);
  EXPECT_EQ(l.invalid, 5);
  EXPECT_EQ(source.progress_note(),
            "  experience gaps 3 missing 5 (per swarm: gaps 2 1, missing 5 0)");
  EXPECT_EQ(source.closing_note(),
            "experience over DDS: 200 decisions in 10 episodes; 3 gaps, 5 missing, 3 repeats, 5 "
            "invalid (2 swarms)\n"
            "  swarm 0 (DDS domain 40): 120 decisions in 6 episodes; 2 gaps, 5 missing, 3 "
            "repeats, 4 invalid\n"
            "  swarm 1 (DDS domain 41): 80 decisions in 4 episodes; 1 gaps, 0 missing, 0 "
            "repeats, 1 invalid");
}

// A swarms.csv path of this test process's own, and a file's whole text.
std::filesystem::path temp_csv(const std::string& tag) {
  return std::filesystem::temp_directory_path() /
         (tag + "_" + std::to_string(::getpid()) + ".csv");
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(RemoteEpisodes, SwarmsCsvHasARowPerSwarmAndIterationAndIsCutBackOnResume) {
  const std::filesystem::path csv = temp_csv("tacc_swarms_csv_test");
  {
    std::vector<FakeLearner*> f;
    RemoteEpisodes<FakeLearner> source(fake_swarms(2, f), 5, RewardKind::kEq3, nullptr);
    ASSERT_TRUE(source.record_swarms(csv, false, 0).ok());
    std::vector<EpisodeOutcome> episodes(2);  // one per swarm: each counts an episode
    for (int it = 0; it < 3; ++it) {
      f[0]->counters_.decisions += 10;
      ASSERT_TRUE(source.run_iteration(kPolicy, it, episodes).ok());
    }
  }
  EXPECT_EQ(read_text(csv), std::string(kSwarmsCsvHeader) +
                            "1,0,40,1,10,0,0,0,0\n1,1,41,1,0,0,0,0,0\n"
                            "2,0,40,2,20,0,0,0,0\n2,1,41,2,0,0,0,0,0\n"
                            "3,0,40,3,30,0,0,0,0\n3,1,41,3,0,0,0,0,0\n");
  {
    std::vector<FakeLearner*> f;
    RemoteEpisodes<FakeLearner> source(fake_swarms(2, f), 5, RewardKind::kEq3, nullptr);
    ASSERT_TRUE(source.record_swarms(csv, true, 1).ok());  // resumed after iteration 1
    std::vector<EpisodeOutcome> episodes(2);
    ASSERT_TRUE(source.run_iteration(kPolicy, 1, episodes).ok());
  }
  EXPECT_EQ(read_text(csv), std::string(kSwarmsCsvHeader) +
                               "1,0,40,1,10,0,0,0,0\n1,1,41,1,0,0,0,0,0\n"
                               "2,0,40,1,0,0,0,0,0\n2,1,41,1,0,0,0,0,0\n");
  std::filesystem::remove(csv);
}

TEST(RemoteEpisodes, OneSwarmWritesNoSwarmsCsv) {
  const std::filesystem::path csv = temp_csv("tacc_swarms_csv_one");
  RemoteEpisodes<FakeLearner> source(std::make_unique<FakeLearner>(), 5, RewardKind::kEq3,
                                     nullptr);
  ASSERT_TRUE(source.record_swarms(csv, false, 0).ok());
  std::vector<EpisodeOutcome> episodes(2);
  ASSERT_TRUE(source.run_iteration(kPolicy, 0, episodes).ok());
  EXPECT_FALSE(std::filesystem::exists(csv));
}

// A run of two swarms resumed with one: the rows after the checkpoint are abandoned and cut, and
// the one swarm adds none.
TEST(RemoteEpisodes, ResumingWithOneSwarmCutsTheSwarmsCsvBackToTheCheckpoint) {
  const std::filesystem::path csv = temp_csv("tacc_swarms_csv_k1");
  {
    std::vector<FakeLearner*> f;
    RemoteEpisodes<FakeLearner> source(fake_swarms(2, f), 5, RewardKind::kEq3, nullptr);
    ASSERT_TRUE(source.record_swarms(csv, false, 0).ok());
    std::vector<EpisodeOutcome> episodes(2);
    for (int it = 0; it < 3; ++it) ASSERT_TRUE(source.run_iteration(kPolicy, it, episodes).ok());
  }
  RemoteEpisodes<FakeLearner> source(std::make_unique<FakeLearner>(), 5, RewardKind::kEq3,
                                     nullptr);
  ASSERT_TRUE(source.record_swarms(csv, true, 1).ok());  // resumed after iteration 1
  std::vector<EpisodeOutcome> episodes(2);
  ASSERT_TRUE(source.run_iteration(kPolicy, 1, episodes).ok());
  EXPECT_EQ(read_text(csv), std::string(kSwarmsCsvHeader) + "1,0,40,1,0,0,0,0,0\n1,1,41,1,0,0,0,0,0\n");
  std::filesystem::remove(csv);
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
