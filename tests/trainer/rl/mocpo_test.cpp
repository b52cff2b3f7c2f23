// MOCPO on a problem with a known optimum: a contextual bandit. Each decision sees x ~ U[0, 1]
// (observation feature 0); transmitting earns reward x and costs 1. With the constraint
// E[cost] <= c_sup = 0.3 the optimal policy transmits exactly when x > 0.7 (the reward-richest
// 30%); unconstrained, it always transmits.
#include "trainer/rl/mocpo.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/trainer/rl/bandit.hpp"

namespace tacc::trainer {
namespace {

using testing::obs;

MocpoOptions bandit_options(bool constrained) {
  MocpoOptions o;
  o.actor = {agent::kObservationSize, 16, 2};
  o.critic = {agent::kObservationSize, 16, 2};
  o.cost_limit = 0.3;
  o.constrained = constrained;
  o.lambda_lr = 0.05;
  o.actor_adam.learning_rate = 1e-3;
  o.critic_adam.learning_rate = 3e-3;
  o.entropy_coef = 0.0;
  o.seed = 7;
  return o;
}

// Seeded: 400 iterations of 512 decisions. Tolerances: the learnt threshold lies between 0.6 and
// 0.8 (a sigmoid of finite slope over a 2x16 network), and the mean cost of the last 50
// iterations within 0.05 of c_sup = 0.3 (dual ascent keeps it oscillating mildly around it).
TEST(Mocpo, LearnsTheConstrainedOptimumOfABandit) {
  Mocpo m(bandit_options(true));
  Rng rng(1);
  double late_cost = 0.0;
  for (int it = 0; it < 400; ++it) {
    const UpdateStats st = m.update(m.prepare(testing::play(m, rng, 512)));
    if (it >= 350) late_cost += st.mean_cost / 50;
  }
  EXPECT_GT(m.policy().transmit_probability(obs(0.95)), 0.8);
  EXPECT_GT(m.policy().transmit_probability(obs(0.8)), 0.5);
  EXPECT_LT(m.policy().transmit_probability(obs(0.6)), 0.5);
  EXPECT_LT(m.policy().transmit_probability(obs(0.4)), 0.2);
  EXPECT_NEAR(late_cost, 0.3, 0.05);
  EXPECT_GT(m.lambda(), 0.0);
}

TEST(Mocpo, UnconstrainedVariantTransmitsEverywhere) {
  Mocpo m(bandit_options(false));
  Rng rng(2);
  for (int it = 0; it < 150; ++it) m.update(m.prepare(testing::play(m, rng, 512)));
  EXPECT_GT(m.policy().transmit_probability(obs(0.4)), 0.8);
  EXPECT_EQ(m.lambda(), 0.0);
}

TEST(Mocpo, LambdaRisesWhenTheConstraintIsViolatedAndFallsToZeroWhenSlack) {
  MocpoOptions o = bandit_options(true);
  o.lambda_init = 1.0;
  o.lambda_lr = 0.1;
  o.lambda_kp = 0.0;  // eq. 18 alone
  Mocpo m(o);
  EXPECT_NEAR(m.update_lambda(0.8), 1.05, 1e-12);  // cost 0.8 > 0.3: up by 0.1 * 0.5
  EXPECT_NEAR(m.update_lambda(0.1), 1.03, 1e-12);  // slack 0.2: down by 0.02
  for (int i = 0; i < 1000; ++i) m.update_lambda(0.0);
  EXPECT_EQ(m.lambda(), 0.0);  // projected: never negative
  // The proportional term adds kp times the current violation to the integral, and goes as soon
  // as the violation does.
  o.lambda_kp = 2.0;
  Mocpo pi(o);
  EXPECT_NEAR(pi.update_lambda(0.8), 1.05 + 2.0 * 0.5, 1e-12);
  EXPECT_NEAR(pi.update_lambda(0.3), 1.05, 1e-12);
  o.constrained = false;
  Mocpo u(o);
  EXPECT_EQ(u.update_lambda(5.0), 0.0);
}

TEST(Mocpo, GaeAlongASplicedTrajectory) {
  MocpoOptions o = bandit_options(true);
  o.gamma = 0.5;
  o.gae_lambda = 1.0;
  Mocpo m(o);
  std::vector<Step> t(3);
  for (int i = 0; i < 3; ++i) {
    t[i].decision.value = 0.0;
    t[i].decision.cost = i == 1 ? 2.0 : 0.0;
    t[i].reward = 1.0;
  }
  t[2].last = true;
  const auto s = m.prepare({t});
  ASSERT_EQ(s.size(), 3u);
  // With zero values and lambda = 1, advantages are discounted returns: 1 + .5 + .25, 1 + .5, 1.
  EXPECT_DOUBLE_EQ(s[0].advantage, 1.75);
  EXPECT_DOUBLE_EQ(s[1].advantage, 1.5);
  EXPECT_DOUBLE_EQ(s[2].advantage, 1.0);
  EXPECT_DOUBLE_EQ(s[0].cost_advantage, 1.0);  // 0 + .5 * 2
  EXPECT_DOUBLE_EQ(s[1].cost, 2.0);
}

// Pad: a padded step is a state of the GAE chain (one more discount, its own value) but no
// sample. With zero values, gamma 0.5, lambda 1: rewards 1, 1 (padded), 1 give the first real
// step 1 + 0.5 + 0.25 = 1.75, where splicing (rewards 2, 1) gives 2 + 0.5 = 2.5.
TEST(Mocpo, PaddedStepsAreStatesOfTheGaeChainButNotSamples) {
  MocpoOptions o = bandit_options(true);
  o.gamma = 0.5;
  o.gae_lambda = 1.0;
  o.critic = {agent::kObservationSize, 4, 1};
  Mocpo m(o);
  m.mutable_critic().mutable_parameters().setZero();
  m.mutable_penalty().mutable_parameters().setZero();
  std::vector<Step> pad(3), splice(2);
  for (auto* t : {&pad, &splice})
    for (Step& s : *t) s.reward = 1.0;
  pad[1].padded = true;
  splice[0].reward = 2.0;
  pad[2].last = splice[1].last = true;
  const auto a = m.prepare({pad});
  const auto b = m.prepare({splice});
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_NEAR(a[0].advantage, 1.75, 1e-12);
  EXPECT_NEAR(b[0].advantage, 2.5, 1e-12);
  EXPECT_NEAR(a[1].advantage, 1.0, 1e-12);
}

// Two episodes per batch that the gate cannot tell apart: in episode 0 (900 decisions)
// transmitting earns -1 plus noise uniform in [-5, 5], in episode 1 (100 decisions) +1. Every
// decision alike, the batch says transmitting loses (0.9 x -1 + 0.1 x 1 < 0) and the gate stops.
// Every episode alike, each episode's advantages count relative to their own spread: the small
// episode's clear gain outweighs the large one's noisy loss, and the gate transmits.
std::vector<std::vector<Step>> two_episodes(const Mocpo& m, Rng& rng) {
  std::vector<std::vector<Step>> t;
  for (int episode = 0; episode < 2; ++episode) {
    for (int i = 0; i < (episode == 0 ? 900 : 100); ++i) {
      Step s;
      Decision& d = s.decision;
      d.episode = episode;
      d.frame = i + 1;
      d.observation = obs(rng.uniform());
      d.action = m.policy().decide(d.observation, rng, false);
      d.log_prob = m.log_prob(d.observation, d.action);
      d.value = m.value(d.observation);
      d.cost_value = m.cost_value(d.observation);
      if (d.action) s.reward = episode == 0 ? -1.0 + rng.uniform(-5, 5) : 1.0;
      s.last = true;
      t.push_back({s});
    }
  }
  return t;
}

// Seeded: 150 iterations of the two episodes each way, for 3 learner seeds.
TEST(Mocpo, EpisodeWeightsLetASmallEpisodeCountAsMuchAsALargeOne) {
  for (uint64_t seed = 10; seed < 13; ++seed) {
    double p[2];
    for (EpisodeWeights w : {EpisodeWeights::kDecisions, EpisodeWeights::kEpisodes}) {
      MocpoOptions o = bandit_options(false);
      o.episode_weights = w;
      o.seed = seed;
      Mocpo m(o);
      Rng rng(seed);
      for (int it = 0; it < 150; ++it) m.update(m.prepare(two_episodes(m, rng)));
      p[static_cast<int>(w)] = m.policy().transmit_probability(obs(0.5));
    }
    EXPECT_LT(p[0], 0.1) << seed;  // decisions: the large episode decides
    EXPECT_GT(p[1], 0.9) << seed;  // episodes: the small episode's clear gain does
  }
}

// The two steps on their own: within each episode the reward advantages have mean 0 and
// deviation 1; then each episode's reward advantages carry N / (E n_e), which averages 1, and
// the cost advantages are left as they were.
TEST(Mocpo, EpisodeWeightsStandardiseWithinAndWeighAcrossEpisodes) {
  std::vector<Sample> s(6);
  const double adv[6] = {1, 3, 10, 20, 30, 40};  // episode 0: 2 samples, episode 1: 4
  for (int i = 0; i < 6; ++i) {
    s[i].episode = i < 2 ? 0 : 1;
    s[i].advantage = adv[i];
    s[i].cost_advantage = 1.0;
  }
  standardise_within_episodes(s);
  EXPECT_NEAR(s[0].advantage, -1.0, 1e-6);
  EXPECT_NEAR(s[1].advantage, 1.0, 1e-6);
  const double sd1 = std::sqrt((15.0 * 15 + 5.0 * 5 + 5.0 * 5 + 15.0 * 15) / 4);  // mean 25
  EXPECT_NEAR(s[2].advantage, -15.0 / sd1, 1e-6);
  EXPECT_NEAR(s[5].advantage, 15.0 / sd1, 1e-6);
  const double before[6] = {s[0].advantage, s[1].advantage, s[2].advantage,
                            s[3].advantage, s[4].advantage, s[5].advantage};
  weigh_episodes_alike(s);
  EXPECT_NEAR(s[0].advantage, -1.5, 1e-6);  // 6 / (2 x 2)
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(s[i].advantage, before[i] * (i < 2 ? 1.5 : 0.75), 1e-12) << i;  // 6 / (2 x 4)
    EXPECT_EQ(s[i].cost_advantage, 1.0) << i;  // the cost term stays per decision
  }
}

// One episode per batch: the weights are all 1 and standardising within it is the batch's own
// normalisation, so both ways learn the same weights.
TEST(Mocpo, OneEpisodePerBatchLearnsTheSameEitherWay) {
  Eigen::VectorXd weights[2];
  for (EpisodeWeights w : {EpisodeWeights::kDecisions, EpisodeWeights::kEpisodes}) {
    MocpoOptions o = bandit_options(true);
    o.episode_weights = w;
    Mocpo m(o);
    Rng rng(5);
    for (int it = 0; it < 20; ++it) m.update(m.prepare(testing::play(m, rng, 256)));
    weights[static_cast<int>(w)] = m.policy().actor().parameters();
  }
  EXPECT_LT((weights[0] - weights[1]).cwiseAbs().maxCoeff(), 1e-6);
}

}  // namespace
}  // namespace tacc::trainer
