#include "trainer/training/selection.hpp"

#include <gtest/gtest.h>

namespace tacc::trainer {
namespace {

SelectionScore score(double reward, double bytes_per_decision) {
  SelectionScore s;
  s.episode_reward = reward;
  s.kb_per_decision = bytes_per_decision / 1000.0;
  return s;
}

TEST(Selection, TheFirstCandidateIsTheBestWhateverItCosts) {
  BestCandidate best(0.040);
  EXPECT_TRUE(best.offer(score(-5, 900)));
}

TEST(Selection, AmongInfeasibleCandidatesTheCheapestWins) {
  BestCandidate best(0.040);
  ASSERT_TRUE(best.offer(score(5, 100)));
  EXPECT_FALSE(best.offer(score(50, 120)));  // a higher reward does not help over the limit
  EXPECT_TRUE(best.offer(score(-1, 80)));
  EXPECT_FALSE(best.offer(score(9, 80)));  // a tie keeps the earlier
}

TEST(Selection, AFeasibleCandidateBeatsAnyInfeasibleOne) {
  BestCandidate best(0.040);
  ASSERT_TRUE(best.offer(score(10, 41)));
  EXPECT_TRUE(best.offer(score(-10, 40)));   // at the limit is within it
  EXPECT_FALSE(best.offer(score(100, 41)));  // and an infeasible one never comes back
}

TEST(Selection, AmongFeasibleCandidatesTheHighestRewardWins) {
  BestCandidate best(0.040);
  ASSERT_TRUE(best.offer(score(-3, 30)));
  EXPECT_TRUE(best.offer(score(-2, 39)));   // dearer but better
  EXPECT_FALSE(best.offer(score(-2, 10)));  // a tie keeps the earlier, however cheap
  EXPECT_FALSE(best.offer(score(-2.5, 1)));
  EXPECT_TRUE(best.offer(score(0, 40)));
}

TEST(Selection, FeasibleMeansWithinTheCostLimit) {
  const BestCandidate best(0.040);
  EXPECT_TRUE(best.feasible(score(0, 40)));
  EXPECT_TRUE(best.feasible(score(0, 0)));
  EXPECT_FALSE(best.feasible(score(0, 40.001)));
}

TEST(Selection, TheScoreIsTheMeanRewardAndT_StarAndTheCostPerDecisionOverAllEpisodes) {
  std::vector<EpisodeOutcome> episodes(2);
  episodes[0].mean_reward = -4;
  episodes[0].convergence_frame = 10;
  episodes[1].mean_reward = -2;
  episodes[1].convergence_frame = 21;
  for (double bytes : {300.0, 0.0, 0.0}) {
    Decision d;
    d.action = bytes > 0;
    d.cost = bytes;
    episodes[0].decisions.push_back(d);
  }
  Decision d;
  d.action = true;
  d.cost = 100;
  episodes[1].decisions.push_back(d);
  const SelectionScore s = score_episodes(episodes);
  EXPECT_DOUBLE_EQ(s.episode_reward, -3.0);
  EXPECT_DOUBLE_EQ(s.convergence_frame, 15.5);
  EXPECT_DOUBLE_EQ(s.kb_per_decision, 0.1);  // 400 B over 4 decisions
  EXPECT_EQ(score_episodes({}).kb_per_decision, 0.0);
}

}  // namespace
}  // namespace tacc::trainer
