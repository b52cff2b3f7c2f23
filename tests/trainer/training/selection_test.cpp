#include "trainer/training/selection.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

namespace tacc::trainer {
namespace {

SelectionScore score(double reward, double bytes_per_decision) {
  SelectionScore s;
  s.episode_reward = reward;
  s.kb_per_decision = bytes_per_decision / 1000.0;
  s.converged_share = 1.0;
  s.transmit_share = 0.5;
  return s;
}

SelectionScore unconverged(double reward, double bytes_per_decision, double share) {
  SelectionScore s = score(reward, bytes_per_decision);
  s.converged_share = share;
  return s;
}

TEST(Selection, ACandidateThatFailsToConvergeIsNeverKept) {
  BestCandidate best(0.040);
  EXPECT_FALSE(best.offer(unconverged(50, 0, 0.0)));  // not even as the first candidate
  EXPECT_FALSE(best.has_best());
  EXPECT_FALSE(best.offer(unconverged(50, 0, 0.9)));  // nor when most episodes converge
  ASSERT_TRUE(best.offer(score(-5, 900)));            // an infeasible one that converges
  EXPECT_FALSE(best.offer(unconverged(100, 10, 0.9)));
  EXPECT_TRUE(best.has_best());
  EXPECT_FALSE(best.best_feasible());
  EXPECT_TRUE(qualifies(score(0, 0)));
  EXPECT_FALSE(qualifies(unconverged(0, 0, 0.999)));
}

TEST(Selection, ARestoredBestIsBeatenOnlyByABetterCandidate) {
  BestCandidate best(0.040);
  best.restore(score(-2, 30), true);
  EXPECT_TRUE(best.has_best());
  EXPECT_FALSE(best.offer(score(-3, 10)));
  EXPECT_FALSE(best.offer(score(-1, 50)));  // better but over the limit
  EXPECT_TRUE(best.offer(score(-1, 40)));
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
  episodes[1].converged = true;
  const SelectionScore s = score_episodes(episodes);
  EXPECT_DOUBLE_EQ(s.episode_reward, -3.0);
  EXPECT_DOUBLE_EQ(s.convergence_frame, 15.5);
  EXPECT_DOUBLE_EQ(s.kb_per_decision, 0.1);  // 400 B over 4 decisions
  EXPECT_DOUBLE_EQ(s.converged_share, 0.5);
  EXPECT_DOUBLE_EQ(s.transmit_share, 0.5);  // 2 of 4 decisions transmitted
  EXPECT_EQ(score_episodes({}).kb_per_decision, 0.0);
}

// The defect: after 30 iterations selection kept a policy that never transmits and never
// converges. A greedy gate whose P(transmit) is e^-50 on the SAR scenario is such a policy.
TEST(CheckpointSelection, APolicyThatNeverTransmitsAndNeverConvergesIsNotKept) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("tacc_selection_unit_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto file = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) +
                                        "/launch/scenarios/sar_10uav_20tasks.json");
  ASSERT_TRUE(file.ok());
  agent::GatePolicy silent = agent::GatePolicy::initial({agent::kObservationSize, 8, 1}, 1);
  agent::Mlp& actor = silent.mutable_actor();
  Eigen::VectorXd p = actor.parameters();
  p.setZero();
  p(p.size() - 1) = -50;  // the output bias: logit -50 whatever the observation
  ASSERT_TRUE(actor.set_parameters(p).ok());
  CheckpointSelection selection(dir, *file,
                                SelectionOptions{900001, 900002, 2, RewardKind::kConflicts, 1.0});
  ASSERT_TRUE(selection.status().ok());
  ASSERT_TRUE(selection.consider(silent, 10, "test").ok());
  EXPECT_FALSE(selection.state().has_best());
  EXPECT_FALSE(fs::exists(dir / "best_policy.pb"));
  std::ifstream in(dir / "selection.csv");
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(header + "\n", kSelectionCsvHeader);
  // iteration 10, within the limit (it sends nothing), not the best, converged on neither seed,
  // never transmitted, does not qualify.
  EXPECT_EQ(row.rfind("10,", 0), 0u) << row;
  ASSERT_GT(row.size(), 10u);
  EXPECT_EQ(row.substr(row.size() - 10), ",1,0,0,0,0") << row;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tacc::trainer
