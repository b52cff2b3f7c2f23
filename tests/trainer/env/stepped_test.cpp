#include "trainer/env/stepped.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "agent/scenario/scenario.hpp"

namespace tacc::trainer {
namespace {

const char* const kSar = TACC_SOURCE_DIR "/launch/scenarios/sar_10uav_20tasks.json";

// Drives a stepped episode with `policy`'s greedy actions; returns its decisions in (frame, agent)
// order and the figures.
EpisodeOutcome drive(const idl::Scenario& file, uint64_t seed, const agent::GatePolicy& policy,
                     std::vector<Decision>* decisions, int* steps,
                     RewardKind reward = RewardKind::kEq3) {
  auto s = agent::resolve_scenario(file, seed);
  EXPECT_TRUE(s.ok());
  SteppedEpisode e(*s, {seed, 0, reward, false, policy.feature_set()});
  *steps = 0;
  while (!e.done()) {
    std::vector<bool> act;
    for (int a : e.deciding()) {
      const agent::Observation& o = e.observation(a);
      act.push_back(policy.transmit_probability(o) >= 0.5);
      Decision d;
      d.agent = a;
      d.frame = e.frame();
      d.observation = o;
      d.action = act.back();
      decisions->push_back(d);
    }
    EXPECT_TRUE(e.act(act).ok());
    ++*steps;
  }
  EXPECT_FALSE(e.act({}).ok());  // over
  return e.outcome();
}

TEST(SteppedEpisode, ExternalActionsReproduceTheInProcessEpisodeOfTheSameGate) {
  const auto file = agent::load_scenario_file(kSar);
  ASSERT_TRUE(file.ok());
  for (const agent::FeatureSet set :
       {agent::FeatureSet::kV1, agent::FeatureSet::kV2, agent::FeatureSet::kV3}) {
    for (uint64_t seed : {5u, 9u}) {
      const auto policy = agent::GatePolicy::initial({agent::kObservationSize, 16, 2}, 3, set);
      std::vector<Decision> got;
      int steps = 0;
      const EpisodeOutcome stepped = drive(*file, seed, policy, &got, &steps);
      const EpisodeOutcome cpp = run_episode(*file, seed, policy, /*greedy=*/true);
      EXPECT_EQ(stepped.frames, cpp.frames);
      EXPECT_EQ(stepped.mean_reward, cpp.mean_reward);
      EXPECT_EQ(stepped.total_reward, cpp.total_reward);
      EXPECT_EQ(stepped.bytes_per_frame, cpp.bytes_per_frame);
      EXPECT_EQ(stepped.convergence_frame, cpp.convergence_frame);
      EXPECT_EQ(stepped.mean_conflict_ratio, cpp.mean_conflict_ratio);
      // The same decisions: run_episode lists them by agent, then frame.
      std::vector<Decision> want = cpp.decisions;
      std::stable_sort(want.begin(), want.end(),
                       [](const Decision& a, const Decision& b) { return a.frame < b.frame; });
      ASSERT_EQ(got.size(), want.size());
      for (size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].frame, want[i].frame);
        EXPECT_EQ(got[i].agent, want[i].agent);
        EXPECT_EQ(got[i].observation, want[i].observation);
        EXPECT_EQ(got[i].action, want[i].action);
      }
      EXPECT_GT(steps, 10);
      EXPECT_LE(steps, stepped.frames);
    }
  }
}

TEST(SteppedEpisode, EveryRewardKindScoresAsTheInProcessEpisode) {
  const auto file = agent::load_scenario_file(kSar);
  ASSERT_TRUE(file.ok());
  const auto policy = agent::GatePolicy::initial({agent::kObservationSize, 16, 2}, 3);
  std::vector<double> rewards;
  for (const RewardKind kind : {RewardKind::kEq3, RewardKind::kConflicts,
                                RewardKind::kConflictShare, RewardKind::kConflictTime}) {
    std::vector<Decision> got;
    int steps = 0;
    const EpisodeOutcome stepped = drive(*file, 4, policy, &got, &steps, kind);
    const EpisodeOutcome cpp = run_episode(*file, 4, policy, /*greedy=*/true, 0, kind);
    EXPECT_EQ(stepped.mean_reward, cpp.mean_reward) << to_string(kind);
    rewards.push_back(stepped.mean_reward);
  }
  // The kinds score differently (the same episode: the conflicts come before convergence).
  EXPECT_NE(rewards[1], rewards[2]);
  EXPECT_NE(rewards[2], rewards[3]);
}

TEST(SteppedEpisode, StepFiguresAddUpToTheEpisode) {
  const auto file = agent::load_scenario_file(kSar);
  ASSERT_TRUE(file.ok());
  auto s = agent::resolve_scenario(*file, 4);
  ASSERT_TRUE(s.ok());
  SteppedEpisode e(*s, {4, 60, RewardKind::kConflicts, true});
  EXPECT_EQ(e.frames(), 60);
  double reward = e.figures().reward;
  int last = e.figures().last_frame;
  while (!e.done()) {
    ASSERT_FALSE(e.deciding().empty());
    EXPECT_FALSE(e.act(std::vector<bool>(e.deciding().size() + 1, true)).ok());
    ASSERT_TRUE(e.act(std::vector<bool>(e.deciding().size(), true)).ok());
    EXPECT_EQ(e.figures().first_frame, last + 1);
    last = e.figures().last_frame;
    reward += e.figures().reward;
    EXPECT_LE(e.figures().reward, 0.0);
  }
  EXPECT_EQ(last, 60);
  EXPECT_DOUBLE_EQ(reward, e.outcome().mean_reward);
  // frames.csv: the header and one row per frame.
  EXPECT_EQ(std::count(e.frames_csv().begin(), e.frames_csv().end(), '\n'), 61);
}

}  // namespace
}  // namespace tacc::trainer
