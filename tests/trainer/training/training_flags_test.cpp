#include "trainer/training/training_flags.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace tacc::trainer {
namespace {

Result<TrainerCommand> parse(std::vector<std::string> args) {
  args.insert(args.begin(), "tacc_trainer");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return parse_trainer_flags(static_cast<int>(argv.size()), argv.data());
}

TEST(TrainingFlags, DefaultsAreTheDocumentedOnes) {
  auto c = parse({"--scenario", "s.json", "--out", "dir"});
  ASSERT_TRUE(c.ok()) << c.error().message;
  const TrainingOptions& t = c->training;
  EXPECT_EQ(t.scenario_path, "s.json");
  EXPECT_EQ(t.out_dir, "dir");
  EXPECT_EQ(t.iterations, 100);
  EXPECT_EQ(t.seed, 1u);
  EXPECT_EQ(t.episodes_per_iteration, 4);
  EXPECT_EQ(t.threads, 2);
  EXPECT_EQ(t.checkpoint_every, 10);
  EXPECT_EQ(t.cost_limit_bytes, -1);
  EXPECT_TRUE(t.constrained);
  EXPECT_FALSE(t.resume);
  EXPECT_EQ(t.aggregation, Aggregation::kSplice);
  EXPECT_EQ(t.reward, RewardKind::kConflicts);  // eq3 telescopes: not the default
  EXPECT_FALSE(t.force);
  EXPECT_TRUE(t.given_flags.count("scenario"));
  EXPECT_FALSE(t.given_flags.count("seed"));
  EXPECT_EQ(t.algorithm, Algorithm::kMocpo);
  EXPECT_EQ(t.select_every, 0);
  EXPECT_EQ(t.select_first_seed, 900001u);
  EXPECT_EQ(t.select_last_seed, 900010u);
  EXPECT_EQ(t.select_average, 0.0);  // the iterates
  EXPECT_FALSE(c->dds);
  EXPECT_FALSE(c->quiet);
  EXPECT_EQ(c->domain, -1);
  EXPECT_EQ(c->dds_timeout_s, 60);
}

TEST(TrainingFlags, EveryFlagReachesItsOption) {
  auto c = parse({"--scenario",
                  "s.json",
                  "--out",
                  "dir",
                  "--mode",
                  "dds",
                  "--iterations",
                  "7",
                  "--seed",
                  "9",
                  "--aggregation",
                  "discard",
                  "--resume",
                  "--episodes-per-iteration",
                  "3",
                  "--threads",
                  "5",
                  "--cost-limit-bytes",
                  "40",
                  "--unconstrained",
                  "--checkpoint-every",
                  "2",
                  "--reward",
                  "conflicts",
                  "--profile",
                  "p.xml",
                  "--domain",
                  "17",
                  "--dds-timeout-s",
                  "5",
                  "--algorithm",
                  "macpo",
                  "--select-every",
                  "4",
                  "--select-seeds",
                  "10-12",
                  "--quiet"});
  ASSERT_TRUE(c.ok()) << c.error().message;
  const TrainingOptions& t = c->training;
  EXPECT_TRUE(c->dds);
  EXPECT_EQ(t.iterations, 7);
  EXPECT_EQ(t.seed, 9u);
  EXPECT_EQ(t.aggregation, Aggregation::kDiscard);
  EXPECT_TRUE(t.resume);
  EXPECT_EQ(t.episodes_per_iteration, 3);
  EXPECT_EQ(t.threads, 5);
  EXPECT_EQ(t.cost_limit_bytes, 40);
  EXPECT_FALSE(t.constrained);
  EXPECT_EQ(t.checkpoint_every, 2);
  EXPECT_EQ(t.reward, RewardKind::kConflicts);
  EXPECT_EQ(c->profile, "p.xml");
  EXPECT_EQ(c->domain, 17);
  EXPECT_EQ(c->dds_timeout_s, 5);
  EXPECT_EQ(t.algorithm, Algorithm::kMacpo);
  EXPECT_EQ(t.select_every, 4);
  EXPECT_EQ(t.select_first_seed, 10u);
  EXPECT_EQ(t.select_last_seed, 12u);
  EXPECT_TRUE(c->quiet);
  // Every flag that shapes the run is recorded as given (a resumed run checks it).
  for (const char* name :
       {"scenario", "iterations", "seed", "aggregation", "episodes-per-iteration",
        "cost-limit-bytes", "reward", "algorithm", "select-every", "select-seeds", "unconstrained"})
    EXPECT_TRUE(t.given_flags.count(name)) << name;
  EXPECT_FALSE(t.given_flags.count("threads"));  // does not shape the run
  // The selection's flags and --drop-features too, since the checkpoint records them.
  auto sel = parse({"--family", "f.json", "--out", "d", "--select-rule", "event-tstar",
                    "--select-tolerance", "1,1,0.01", "--select-thresholds", "0.4,0.3",
                    "--drop-features", "queue_fill"});
  ASSERT_TRUE(sel.ok()) << sel.error().message;
  for (const char* name : {"select-rule", "select-tolerance", "select-thresholds", "drop-features"})
    EXPECT_TRUE(sel->training.given_flags.count(name)) << name;
  auto averaged = parse({"--family", "f.json", "--out", "d", "--select-average", "0.9"});
  ASSERT_TRUE(averaged.ok()) << averaged.error().message;
  EXPECT_EQ(averaged->training.select_average, 0.9);
  EXPECT_TRUE(averaged->training.given_flags.count("select-average"));
  // On a resume the rule is the checkpoint's: the tolerance is checked once it is read.
  EXPECT_TRUE(parse({"--out", "d", "--resume", "--select-tolerance", "1,1,0.01"}).ok());
  EXPECT_FALSE(parse({"--out", "d", "--resume", "--select-rule", "reward", "--select-tolerance",
                      "1,1,0.01"})
                   .ok());
  std::string many;
  for (int i = 1; i <= 1001; ++i) many += (i > 1 ? "," : "") + std::to_string(i / 1002.0);
  auto too_many = parse({"--out", "d", "--scenario", "s", "--select-thresholds", many});
  ASSERT_FALSE(too_many.ok());
  EXPECT_EQ(too_many.error().message, "--select-thresholds: at most 1000 thresholds, got 1001");
  auto none = parse({"--family", "f.json", "--out", "d"});
  ASSERT_TRUE(none.ok());
  for (const char* name : {"select-rule", "select-tolerance", "select-thresholds", "drop-features"})
    EXPECT_FALSE(none->training.given_flags.count(name)) << name;
}

TEST(TrainingFlags, LearningFlagsReachTheLearner) {
  const MocpoOptions d;
  auto plain = parse({"--scenario", "s.json", "--out", "dir"});
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->training.learner.actor, d.actor);
  EXPECT_EQ(plain->training.learner.critic, d.critic);
  EXPECT_EQ(plain->training.learner.clip, d.clip);
  EXPECT_EQ(plain->training.learner.epochs, d.epochs);
  auto c = parse({"--scenario", "s.json", "--out", "dir", "--actor-hidden", "16", "--actor-layers",
                  "3", "--critic-hidden", "48", "--critic-layers", "1", "--actor-lr", "0.001",
                  "--critic-lr", "0.002", "--clip", "0.1", "--entropy", "0", "--gae-lambda", "0.9",
                  "--gamma", "0.95", "--epochs", "2", "--minibatch", "64",
                  "--episode-weights", "episodes"});
  ASSERT_TRUE(c.ok()) << c.error().message;
  const MocpoOptions& m = c->training.learner;
  EXPECT_EQ(m.actor, (agent::MlpShape{d.actor.inputs, 16, 3}));
  EXPECT_EQ(m.critic, (agent::MlpShape{d.critic.inputs, 48, 1}));
  EXPECT_DOUBLE_EQ(m.actor_adam.learning_rate, 0.001);
  EXPECT_DOUBLE_EQ(m.critic_adam.learning_rate, 0.002);
  EXPECT_DOUBLE_EQ(m.clip, 0.1);
  EXPECT_DOUBLE_EQ(m.entropy_coef, 0);
  EXPECT_DOUBLE_EQ(m.gae_lambda, 0.9);
  EXPECT_DOUBLE_EQ(m.gamma, 0.95);
  EXPECT_EQ(m.epochs, 2);
  EXPECT_EQ(m.minibatch, 64);
  EXPECT_EQ(m.episode_weights, EpisodeWeights::kEpisodes);
  EXPECT_EQ(plain->training.learner.episode_weights, EpisodeWeights::kDecisions);
  auto family = parse({"--family", "f.json", "--out", "dir"});
  ASSERT_TRUE(family.ok()) << family.error().message;
  EXPECT_EQ(family->training.learner.episode_weights, EpisodeWeights::kEpisodes);
  EXPECT_FALSE(family->training.given_flags.count("episode-weights"));
  auto family_decisions =
      parse({"--family", "f.json", "--out", "dir", "--episode-weights", "decisions"});
  ASSERT_TRUE(family_decisions.ok()) << family_decisions.error().message;
  EXPECT_EQ(family_decisions->training.learner.episode_weights, EpisodeWeights::kDecisions);
  auto family_baseline = parse({"--family", "f.json", "--out", "dir", "--algorithm", "hatrpo"});
  ASSERT_TRUE(family_baseline.ok()) << family_baseline.error().message;
  EXPECT_EQ(family_baseline->training.learner.episode_weights, EpisodeWeights::kDecisions);
  for (const char* flag : kLearningFlags) EXPECT_TRUE(c->training.given_flags.count(flag)) << flag;
  for (const auto& [flag, value] : std::vector<std::pair<std::string, std::string>>{
           {"--clip", "0"}, {"--actor-layers", "9"}, {"--gae-lambda", "1.5"}, {"--epochs", "x"},
           {"--actor-lr", "-1"}, {"--episode-weights", "swarms"}}) {
    auto bad = parse({"--scenario", "s.json", "--out", "dir", flag, value});
    ASSERT_FALSE(bad.ok()) << flag;
    EXPECT_EQ(bad.error().message.rfind(flag + ":", 0), 0u) << bad.error().message;
  }
}

TEST(TrainingFlags, RestartsAreInProcessWithSelectionAndWithinTheirRange) {
  auto plain = parse({"--family", "f.json", "--out", "d"});
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->restarts, 1);
  EXPECT_FALSE(plain->restarts_given);
  auto two = parse({"--family", "f.json", "--out", "d", "--restarts", "2"});
  ASSERT_TRUE(two.ok()) << two.error().message;
  EXPECT_EQ(two->restarts, 2);
  EXPECT_TRUE(two->restarts_given);
  for (const char* count : {"0", "65", "two"})
    EXPECT_FALSE(parse({"--family", "f.json", "--out", "d", "--restarts", count}).ok()) << count;
  auto dds = parse({"--scenario", "s.json", "--out", "d", "--mode", "dds", "--select-every", "5",
                    "--restarts", "2"});
  ASSERT_FALSE(dds.ok());
  EXPECT_NE(dds.error().message.find("--restarts is for --mode inprocess"), std::string::npos);
  auto unselected = parse({"--scenario", "s.json", "--out", "d", "--restarts", "2"});
  ASSERT_FALSE(unselected.ok());
  EXPECT_NE(unselected.error().message.find("needs checkpoint selection"), std::string::npos)
      << unselected.error().message;
  EXPECT_TRUE(parse({"--out", "d", "--resume", "--restarts", "2"}).ok());  // the checkpoint's
}

TEST(TrainingFlags, CombineAndNewsFitsSayWhatARunOfRestartsDelivers) {
  auto plain = parse({"--family", "f.json", "--out", "d", "--restarts", "3"});
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(plain->training.ensemble);
  EXPECT_FALSE(plain->training.news_fits);
  auto both = parse({"--family", "f.json", "--out", "d", "--restarts", "3", "--combine",
                     "ensemble", "--news-fits"});
  ASSERT_TRUE(both.ok()) << both.error().message;
  EXPECT_TRUE(both->training.ensemble);
  EXPECT_TRUE(both->training.news_fits);
  EXPECT_TRUE(both->training.given_flags.count("combine"));
  EXPECT_TRUE(both->training.given_flags.count("news-fits"));
  auto bad = parse({"--family", "f.json", "--out", "d", "--restarts", "3", "--combine", "mean"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("--combine: must be best or ensemble, got 'mean'"),
            std::string::npos);
  for (const char* flag : {"--combine", "--news-fits"}) {
    std::vector<std::string> args = {"--family", "f.json", "--out", "d", flag};
    if (std::string(flag) == "--combine") args.push_back("ensemble");
    auto single = parse(args);
    ASSERT_FALSE(single.ok()) << flag;
    EXPECT_NE(single.error().message.find("give --restarts K (K >= 2)"), std::string::npos)
        << single.error().message;
  }
  EXPECT_TRUE(parse({"--out", "d", "--resume", "--news-fits"}).ok());  // the checkpoint's count
}

TEST(TrainingFlags, TrainWithNewsFitsIsForSingleRunsAndRestartsInProcess) {
  auto single = parse({"--family", "f.json", "--out", "d", "--train-with-news-fits"});
  ASSERT_TRUE(single.ok()) << single.error().message;
  EXPECT_TRUE(single->training.train_news_fits);
  EXPECT_FALSE(single->training.news_fits);
  EXPECT_TRUE(single->training.given_flags.count("train-with-news-fits"));
  EXPECT_FALSE(parse({"--family", "f.json", "--out", "d"})->training.train_news_fits);
  EXPECT_TRUE(parse({"--family", "f.json", "--out", "d", "--restarts", "3", "--combine",
                     "ensemble", "--train-with-news-fits"})
                  .ok());
  auto dds = parse({"--scenario", "s.json", "--out", "d", "--mode", "dds",
                    "--train-with-news-fits"});
  ASSERT_FALSE(dds.ok());
  EXPECT_NE(dds.error().message.find("--train-with-news-fits is for --mode inprocess"),
            std::string::npos)
      << dds.error().message;
}

TEST(TrainingFlags, EqThreeStaysANamedReward) {
  auto c = parse({"--scenario", "s.json", "--out", "dir", "--reward", "eq3"});
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->training.reward, RewardKind::kEq3);
}

TEST(TrainingFlags, ForceAsksForAFreshRunAndExcludesResume) {
  auto c = parse({"--scenario", "s.json", "--out", "dir", "--force"});
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_TRUE(c->training.force);
  auto both = parse({"--scenario", "s.json", "--out", "dir", "--force", "--resume"});
  ASSERT_FALSE(both.ok());
  EXPECT_EQ(both.error().message, "--resume and --force exclude each other");
}

TEST(TrainingFlags, AResumeMayLeaveTheScenarioToTheCheckpoint) {
  auto c = parse({"--out", "dir", "--resume"});
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->training.scenario_path, "");
  EXPECT_FALSE(c->training.given_flags.count("scenario"));
  EXPECT_FALSE(parse({"--out", "dir"}).ok());
}

TEST(TrainingFlags, AFamilyReplacesTheScenarioAndSelectsByDefault) {
  auto c = parse({"--family", "f.json", "--out", "dir"});
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_TRUE(c->training.family);
  EXPECT_EQ(c->training.scenario_path, "f.json");
  EXPECT_EQ(c->training.select_every, 5);  // selection on held-out draws is the default
  EXPECT_EQ(c->training.select_first_seed, 900001u);  // on 30 draws
  EXPECT_EQ(c->training.select_last_seed, 900030u);
  EXPECT_EQ(c->training.select_rule, SelectRule::kEventTstar);  // judged against the event gate
  EXPECT_EQ(c->training.select_tolerance.factor, 1.0);
  EXPECT_EQ(c->training.select_tolerance.frames, 1.0);
  EXPECT_EQ(c->training.select_tolerance.mean_excess, 0.0);
  EXPECT_FALSE(c->training.select_keep_candidates);
  auto tol = parse({"--family", "f.json", "--out", "dir", "--select-tolerance", "1.1,2,0.01",
                    "--select-keep-candidates"});
  ASSERT_TRUE(tol.ok()) << tol.error().message;
  EXPECT_EQ(tol->training.select_tolerance.factor, 1.1);
  EXPECT_EQ(tol->training.select_tolerance.frames, 2.0);
  EXPECT_EQ(tol->training.select_tolerance.mean_excess, 0.01);
  EXPECT_TRUE(tol->training.select_keep_candidates);
  EXPECT_TRUE(c->training.given_flags.count("family"));
  auto off = parse({"--family", "f.json", "--out", "dir", "--select-every", "0"});
  ASSERT_TRUE(off.ok());
  EXPECT_EQ(off->training.select_every, 0);
  auto plain = parse({"--scenario", "s.json", "--out", "dir"});
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(plain->training.family);
  EXPECT_EQ(plain->training.select_every, 0);
  EXPECT_EQ(plain->training.select_rule, SelectRule::kReward);
  auto rule = parse({"--family", "f.json", "--out", "dir", "--select-rule", "reward"});
  ASSERT_TRUE(rule.ok());
  EXPECT_EQ(rule->training.select_rule, SelectRule::kReward);
  auto time = parse({"--family", "f.json", "--out", "dir", "--reward", "conflict-time"});
  ASSERT_TRUE(time.ok());
  EXPECT_EQ(time->training.reward, RewardKind::kConflictTime);
  EXPECT_TRUE(time->training.dropped_features.empty());
  EXPECT_EQ(time->training.select_thresholds, std::vector<double>{0.5});
  auto thresholds = parse({"--family", "f.json", "--out", "dir", "--select-thresholds", "0.5,0.2"});
  ASSERT_TRUE(thresholds.ok());
  EXPECT_EQ(thresholds->training.select_thresholds, (std::vector<double>{0.5, 0.2}));
  auto drop = parse({"--family", "f.json", "--out", "dir", "--drop-features", "a,b_c"});
  ASSERT_TRUE(drop.ok());
  EXPECT_EQ(drop->training.dropped_features, (std::vector<std::string>{"a", "b_c"}));
  auto both = parse({"--scenario", "s.json", "--family", "f.json", "--out", "dir"});
  ASSERT_FALSE(both.ok());
  EXPECT_EQ(both.error().message, "--scenario and --family exclude each other");
  auto dds = parse({"--family", "f.json", "--out", "dir", "--mode", "dds"});
  ASSERT_FALSE(dds.ok());
  EXPECT_NE(dds.error().message.find("--family is for --mode inprocess"), std::string::npos);
}

TEST(TrainingFlags, HelpNeedsNothingElse) {  // it answered "unknown flag --help"
  for (const char* h : {"-h", "--help"}) {
    auto c = parse({h});
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_TRUE(c->help);
    EXPECT_FALSE(c->version);
  }
}

TEST(TrainingFlags, BadFlagsAreNamed) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--out", "d"}, "--scenario and --out are required"},
      {{"--scenario", "s", "--out", "d", "--mode", "mpi"},
       "--mode: must be inprocess or dds, got 'mpi'"},
      {{"--scenario", "s", "--out", "d", "--domain", "3"},
       "--profile, --domain and --dds-timeout-s are for --mode dds"},
      {{"--scenario", "s", "--out", "d", "--reward", "wins"},
       "--reward: must be eq3, conflicts, conflict-share or conflict-time, got 'wins'"},
      {{"--scenario", "s", "--out", "d", "--select-rule", "fast"},
       "--select-rule: must be reward or event-tstar, got 'fast'"},
      {{"--scenario", "s", "--out", "d", "--select-thresholds", "0.5,1"},
       "--select-thresholds: each must be a number in (0, 1), got '1'"},
      {{"--scenario", "s", "--out", "d", "--select-tolerance", "1,1"},
       "--select-tolerance is event-tstar's bound; --select-rule is reward"},
      {{"--family", "f", "--out", "d", "--select-average", "1"},
       "--select-average: must be in [0.000000, 0.999000], got 1"},
      {{"--scenario", "s", "--out", "d", "--select-average", "0.9"},
       "--select-average averages the selection's candidates: the run has no selection rounds "
       "(--select-every 0)"},
      {{"--scenario", "s", "--out", "d", "--select-thresholds", "0.3,0.2,0.3"},
       "--select-thresholds: '0.3' is given twice"},
      {{"--scenario", "s", "--out", "d", "--select-thresholds", "0.4,"},
       "--select-thresholds: each must be a number in (0, 1), got ''"},
      {{"--family", "s", "--out", "d", "--select-tolerance", "0.5,1"},
       "--select-tolerance: must be F,N or F,N,E (t* at most F x the event gate's + N frames, "
       "beyond it a mean relative excess of E; F in [1, 10], N in [0, 1000], E in [0, 1]), got "
       "'0.5,1'"},
      {{"--scenario", "s", "--out", "d", "--aggregation", "mix"},
       "--aggregation: must be splice, pad or discard, got 'mix'"},
      {{"--scenario", "s", "--out", "d", "--algorithm", "dqn"},
       "--algorithm: must be mocpo, a2po, hatrpo or macpo, got 'dqn'"},
  };
  for (const auto& [args, message] : cases) {
    auto c = parse(args);
    ASSERT_FALSE(c.ok()) << message;
    EXPECT_EQ(c.error().code, Code::kInvalidArgument);
    EXPECT_EQ(c.error().message, message);
  }
  auto seeds = parse({"--scenario", "s", "--out", "d", "--select-seeds", "9-1"});
  ASSERT_FALSE(seeds.ok());
  EXPECT_NE(seeds.error().message.find("--select-seeds"), std::string::npos);
  auto range = parse({"--scenario", "s", "--out", "d", "--episodes-per-iteration", "65"});
  ASSERT_FALSE(range.ok());
  EXPECT_NE(range.error().message.find("--episodes-per-iteration"), std::string::npos);
  for (const char* w : {"1.5", "-0.1", "nan", "half"}) {
    auto bad = parse({"--scenario", "s", "--out", "d", "--cost-before-tstar", w});
    ASSERT_FALSE(bad.ok()) << w;
    EXPECT_NE(bad.error().message.find("--cost-before-tstar"), std::string::npos)
        << bad.error().message;
  }
  auto loose = parse(
      {"--scenario", "s", "--out", "d", "--cost-before-tstar", "0", "--unconstrained"});
  ASSERT_FALSE(loose.ok());
  EXPECT_EQ(loose.error().message,
            "--cost-before-tstar weighs the cost of the constraint, which --unconstrained turns "
            "off");
}

TEST(TrainingFlags, TheCostBeforeTstarWeighsTheEarlyBytes) {
  auto plain = parse({"--scenario", "s", "--out", "d"});
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->training.cost_before_tstar, 1.0);
  EXPECT_FALSE(plain->training.given_flags.count("cost-before-tstar"));
  auto c = parse({"--scenario", "s", "--out", "d", "--cost-before-tstar", "0.25"});
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->training.cost_before_tstar, 0.25);
  EXPECT_TRUE(c->training.given_flags.count("cost-before-tstar"));
}

}  // namespace
}  // namespace tacc::trainer
