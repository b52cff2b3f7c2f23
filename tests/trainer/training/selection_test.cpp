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

SelectionScore timed(double tstar, double bytes_per_decision) {
  SelectionScore s = score(0, bytes_per_decision);
  s.convergence_frame = tstar;
  return s;
}

TEST(Selection, EventTstarKeepsTheCheapestCandidateNoSlowerThanTheEventGate) {
  BestCandidate best(0.040, SelectRule::kEventTstar, 50.0);
  ASSERT_TRUE(best.offer(timed(80, 10)));   // the first, slower than the event gate
  EXPECT_FALSE(best.offer(timed(90, 5)));   // slower still: cheaper does not help
  EXPECT_TRUE(best.offer(timed(60, 200)));  // among the slower, the faster wins
  EXPECT_TRUE(best.offer(timed(50, 300)));  // at the event gate's t* beats any slower one
  EXPECT_FALSE(best.offer(timed(70, 1)));
  EXPECT_FALSE(best.offer(timed(30, 300)));  // a tie in bytes keeps the earlier, however fast
  EXPECT_TRUE(best.offer(timed(49, 100)));   // among those at or under it, the cheapest
  EXPECT_FALSE(best.offer(timed(20, 120)));
  EXPECT_FALSE(best.best_feasible());        // the cost limit is reported, not a rule
  EXPECT_FALSE(best.offer(unconverged(0, 1, 0.9)));  // and one that fails to converge never
  EXPECT_TRUE(best.within_reference(timed(50, 0)));
  EXPECT_FALSE(best.within_reference(timed(50.1, 0)));
  EXPECT_TRUE(BestCandidate(0.040).within_reference(timed(1e9, 0)));  // reward: no reference
}

SelectionScore per_seed(std::vector<double> tstars, double bytes_per_decision) {
  double sum = 0;
  for (double t : tstars) sum += t;
  SelectionScore s = timed(sum / tstars.size(), bytes_per_decision);
  s.convergence_frames = std::move(tstars);
  return s;
}

// Seed by seed: a gate much faster on a large swarm but slower on a small one is not within,
// whatever its mean; each seed allows 10% + 2 frames of noise.
TEST(Selection, EventTstarComparesSeedBySeed) {
  BestCandidate best(0.040, SelectRule::kEventTstar, per_seed({100, 20}, 300),
                     SelectTolerance{1.1, 2.0});
  const SelectionScore fast_on_average = per_seed({60, 30}, 10);  // mean 45 < 60
  EXPECT_FALSE(best.within_reference(fast_on_average));
  EXPECT_DOUBLE_EQ(best.excess(fast_on_average), (30 - 24) / 20.0);
  EXPECT_TRUE(best.within_reference(per_seed({112, 24}, 0)));  // at 1.1 x + 2 on both
  EXPECT_FALSE(best.within_reference(per_seed({112.5, 24}, 0)));
  ASSERT_TRUE(best.offer(fast_on_average));
  EXPECT_FALSE(best.offer(per_seed({10, 40}, 1)));  // further beyond on the small one
  EXPECT_TRUE(best.offer(per_seed({110, 21}, 200)));
  EXPECT_FALSE(best.offer(per_seed({50, 10}, 201)));  // within too, but dearer
  EXPECT_TRUE(best.offer(per_seed({111, 23}, 150)));
}

// --select-tolerance F,N moves the per-seed bound to F x the event gate's t* + N frames.
TEST(Selection, TheToleranceSetsThePerSeedBound) {
  const SelectionScore event = per_seed({100, 20}, 300);
  BestCandidate exact(0.040, SelectRule::kEventTstar, event, SelectTolerance{1.0, 0.0});
  EXPECT_TRUE(exact.within_reference(per_seed({100, 20}, 0)));
  EXPECT_FALSE(exact.within_reference(per_seed({100, 21}, 0)));
  EXPECT_DOUBLE_EQ(exact.excess(per_seed({100, 21}, 0)), 1 / 20.0);
  BestCandidate loose(0.040, SelectRule::kEventTstar, event, SelectTolerance{1.5, 5.0});
  EXPECT_TRUE(loose.within_reference(per_seed({155, 35}, 0)));
  EXPECT_FALSE(loose.within_reference(per_seed({155, 35.5}, 0)));
  // E: the seeds' excess (each over the event gate's t*) may average up to E.
  BestCandidate budget(0.040, SelectRule::kEventTstar, event, SelectTolerance{1.0, 0.0, 0.05});
  EXPECT_TRUE(budget.within_reference(per_seed({100, 22}, 0)));    // (22 - 20) / 20 / 2 = 0.05
  EXPECT_FALSE(budget.within_reference(per_seed({100, 22.5}, 0)));  // 0.0625
  EXPECT_TRUE(budget.within_reference(per_seed({105, 20}, 0)));    // 5 / 100 / 2 = 0.025
  // Within the budget, the cheaper wins over one that is within the bound on every seed.
  ASSERT_TRUE(budget.offer(per_seed({100, 20}, 300)));
  EXPECT_TRUE(budget.offer(per_seed({100, 22}, 100)));
  EXPECT_FALSE(budget.offer(per_seed({90, 23}, 10)));  // beyond the budget: never over one within
}

// Under event-tstar a candidate must converge wherever the event gate does, not on every draw:
// a draw the event gate leaves unconverged too does not rule a candidate out.
TEST(Selection, EventTstarQualifiesOnTheDrawsTheEventGateConverges) {
  SelectionScore event = per_seed({100, 400}, 300);
  event.converged = {1, 0};
  event.converged_share = 0.5;
  BestCandidate best(0.040, SelectRule::kEventTstar, event);
  SelectionScore same = per_seed({90, 400}, 100);
  same.converged = {1, 0};
  same.converged_share = 0.5;
  EXPECT_FALSE(qualifies(same));
  EXPECT_TRUE(best.candidate_qualifies(same));
  EXPECT_TRUE(best.offer(same));
  SelectionScore lost = per_seed({400, 90}, 50);
  lost.converged = {0, 1};
  lost.converged_share = 0.5;
  EXPECT_FALSE(best.candidate_qualifies(lost));
  EXPECT_FALSE(best.offer(lost));
  // Under reward every draw must converge.
  BestCandidate by_reward(0.040, SelectRule::kReward, event);
  EXPECT_FALSE(by_reward.candidate_qualifies(same));
}

TEST(Selection, ToleranceTextIsFactorCommaFrames) {
  auto t = parse_select_tolerance("1.05,1");
  ASSERT_TRUE(t.ok());
  EXPECT_DOUBLE_EQ(t->factor, 1.05);
  EXPECT_DOUBLE_EQ(t->frames, 1.0);
  EXPECT_DOUBLE_EQ(t->bound(40), 43.0);
  EXPECT_DOUBLE_EQ(t->mean_excess, 0.0);
  auto e = parse_select_tolerance("1,0,0.02");
  ASSERT_TRUE(e.ok());
  EXPECT_DOUBLE_EQ(e->mean_excess, 0.02);
  for (const char* bad : {"", "1.1", "1.1,", ",2", "0.9,2", "1.1,-1", "x,2", "1.1,2,3",
                          "1.1,2,-0.1", "1,0,0.02,1", "1,0,", "11,0"}) {
    auto r = parse_select_tolerance(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.error().message.find(std::string("'") + bad + "'"), std::string::npos) << bad;
  }
}

TEST(Selection, ARestoredBestUnderEventTstarKeepsItsT_Star) {
  BestCandidate best(0.040, SelectRule::kEventTstar, 50.0);
  best.restore(timed(40, 30), true);
  EXPECT_FALSE(best.offer(timed(60, 1)));
  EXPECT_FALSE(best.offer(timed(45, 31)));
  EXPECT_TRUE(best.offer(timed(45, 29)));
}

TEST(Selection, SelectRuleNames) {
  EXPECT_EQ(*parse_select_rule("reward"), SelectRule::kReward);
  EXPECT_EQ(*parse_select_rule("event-tstar"), SelectRule::kEventTstar);
  EXPECT_STREQ(to_string(SelectRule::kEventTstar), "event-tstar");
  auto bad = parse_select_rule("fast");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "must be reward or event-tstar, got 'fast'");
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
namespace fs = std::filesystem;

// A fresh temporary directory named `name` and this process.
fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

Result<idl::Scenario> sar_scenario() {
  return agent::load_scenario_file(std::string(TACC_SOURCE_DIR) +
                                   "/launch/scenarios/sar_10uav_20tasks.json");
}

TEST(CheckpointSelection, APolicyThatNeverTransmitsAndNeverConvergesIsNotKept) {
  const fs::path dir = fresh_dir("tacc_selection_unit");
  auto file = sar_scenario();
  ASSERT_TRUE(file.ok());
  agent::GatePolicy silent = agent::GatePolicy::initial({agent::kObservationSize, 8, 1}, 1);
  agent::Mlp& actor = silent.mutable_actor();
  Eigen::VectorXd p = actor.parameters();
  p.setZero();
  p(p.size() - 1) = -50;  // the output bias: logit -50 whatever the observation
  ASSERT_TRUE(actor.set_parameters(p).ok());
  CheckpointSelection selection(dir, *file,
                                SelectionOptions{900001, 900002, 2, RewardKind::kConflicts, 1.0, SelectRule::kReward, {}, {}, false});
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

// event-tstar runs the event gate once on the selection seeds: its mean t* is the reference, and
// the event gate itself as a candidate would just reach it.
TEST(CheckpointSelection, EventTstarMeasuresTheEventGateOnTheSelectionSeeds) {
  const fs::path dir = fresh_dir("tacc_selection_event");
  auto file = sar_scenario();
  ASSERT_TRUE(file.ok());
  SelectionOptions o{900001, 900002, 2, RewardKind::kConflicts, 1.0, SelectRule::kEventTstar, {}, {}, false};
  CheckpointSelection selection(dir, *file, o);
  ASSERT_TRUE(selection.status().ok());
  agent::GateOptions event;
  event.kind = agent::GateKind::kEvent;
  const double expected =
      (run_gated_episode(*file, 900001, event).convergence_frame +
       run_gated_episode(*file, 900002, event).convergence_frame) / 2.0;
  EXPECT_GT(expected, 0.0);
  EXPECT_DOUBLE_EQ(selection.reference_tstar(), expected);
  EXPECT_EQ(selection.reference().convergence_frames.size(), 2u);
  EXPECT_GT(selection.reference().kb_per_decision, 0.0);
  // Its t* per seed is written for re-judging after the run.
  std::ifstream ref(dir / "selection_reference.csv");
  std::string line;
  std::getline(ref, line);
  EXPECT_EQ(line, "seed,convergence_frame,converged");
  for (int d = 0; d < 2; ++d) {
    ASSERT_TRUE(std::getline(ref, line));
    std::ostringstream want;
    want << 900001 + d << "," << selection.reference().convergence_frames[d] << ","
         << int(selection.reference().converged[d]);
    EXPECT_EQ(line, want.str());
  }
  o.rule = SelectRule::kReward;
  EXPECT_EQ(CheckpointSelection(dir, *file, o).reference_tstar(), 0.0);
  fs::remove_all(dir);
}

// --select-keep-candidates saves every (round, threshold) candidate with its threshold folded in;
// selection_thresholds.csv lists each candidate's t* per seed.
TEST(CheckpointSelection, EveryCandidateIsKeptWithItsPerSeedTStar) {
  const fs::path dir = fresh_dir("tacc_selection_keep");
  auto file = sar_scenario();
  ASSERT_TRUE(file.ok());
  SelectionOptions o{900001, 900002, 2, RewardKind::kConflicts, 1.0, SelectRule::kEventTstar,
                     {0.5, 0.25}, {}, true};
  CheckpointSelection selection(dir, *file, o);
  ASSERT_TRUE(selection.status().ok());
  const agent::GatePolicy policy = agent::GatePolicy::initial({agent::kObservationSize, 8, 1}, 5);
  ASSERT_TRUE(selection.consider(policy, 10, "test").ok());
  auto at_half = agent::GatePolicy::load((dir / "candidates/iteration_10_threshold_0.5.pb").string());
  auto at_quarter =
      agent::GatePolicy::load((dir / "candidates/iteration_10_threshold_0.25.pb").string());
  ASSERT_TRUE(at_half.ok()) << at_half.error().message;
  ASSERT_TRUE(at_quarter.ok()) << at_quarter.error().message;
  EXPECT_EQ(at_half->actor().parameters(), policy.actor().parameters());
  EXPECT_EQ(at_quarter->actor().parameters(), policy.with_greedy_threshold(0.25).actor().parameters());
  std::ifstream csv(dir / "selection_thresholds.csv");
  std::string header, row;
  std::getline(csv, header);
  EXPECT_EQ(header.substr(header.size() - 26), ",excess,convergence_frames");
  std::getline(csv, row);
  const std::string frames = row.substr(row.rfind(',') + 1);
  ASSERT_NE(frames.find(';'), std::string::npos) << row;  // two seeds
  fs::remove_all(dir);
}

// A best restored on --resume keeps its place: the same policy offered again beats it neither in
// the resumed selection nor in the uninterrupted one (ties keep the earlier). On SAR every
// converging candidate has the event gate's t*, so this case cannot tell per-seed judging from
// judging on means; the next test does.
TEST(CheckpointSelection, AResumedBestIsJudgedSeedBySeedAsBefore) {
  const fs::path dir = fresh_dir("tacc_selection_resume");
  auto file = sar_scenario();
  ASSERT_TRUE(file.ok());
  SelectionOptions o{900001, 900003, 2, RewardKind::kConflicts, 1.0, SelectRule::kEventTstar,
                     {0.5, 0.2}, {}, false};
  const agent::GatePolicy policy = agent::GatePolicy::initial({agent::kObservationSize, 8, 1}, 7);
  CheckpointSelection first(dir, *file, o);
  ASSERT_TRUE(first.consider(policy, 10, "test").ok());
  ASSERT_TRUE(first.state().has_best());
  const idl::SelectionState state = first.state();
  CheckpointSelection resumed(dir, *file, o, &state);
  ASSERT_TRUE(resumed.status().ok()) << resumed.status().message();
  EXPECT_EQ(resumed.best_within_reference(), first.best_within_reference());
  // The same policy again beats neither (ties keep the earlier), whether resumed or not.
  ASSERT_TRUE(first.consider(policy, 20, "test").ok());
  ASSERT_TRUE(resumed.consider(policy, 20, "test").ok());
  EXPECT_EQ(first.state().best_iteration(), 10u);
  EXPECT_EQ(resumed.state().best_iteration(), 10u);
  fs::remove_all(dir);
}

// The case that tells the two apart: a best within a loose per-seed bound (every seed's t* at most
// the event gate's + 1000 frames) whose mean t* is far above the event gate's. Judged on its means
// alone, as the checkpoint's fields would have it, the resumed best would not be within.
TEST(CheckpointSelection, AResumedBestWithinPerSeedButSlowerOnAverageStaysWithin) {
  const fs::path dir = fresh_dir("tacc_selection_resume_loose");
  auto file = sar_scenario();
  ASSERT_TRUE(file.ok());
  file->set_episode_frames(600);  // time for a gate that holds back to converge by the floor
  SelectionOptions o{900001, 900003, 2, RewardKind::kConflicts, 1.0, SelectRule::kEventTstar,
                     {0.99}, {1.0, 1000.0, 0.0}, false};
  // Greedy at P > 0.99 the gate mostly holds back; the safety floor's repairs converge it.
  const agent::GatePolicy policy = agent::GatePolicy::initial({agent::kObservationSize, 8, 1}, 7);
  CheckpointSelection first(dir, *file, o);
  ASSERT_TRUE(first.consider(policy, 10, "test").ok());
  ASSERT_TRUE(first.state().has_best());
  ASSERT_TRUE(first.best_within_reference());
  ASSERT_GT(first.state().best_convergence_frame(), first.reference_tstar());  // slower on average
  const idl::SelectionState state = first.state();
  CheckpointSelection resumed(dir, *file, o, &state);
  ASSERT_TRUE(resumed.status().ok()) << resumed.status().message();
  EXPECT_TRUE(resumed.best_within_reference());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tacc::trainer
