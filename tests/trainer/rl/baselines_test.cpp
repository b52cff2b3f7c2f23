// The baselines' core updates on problems with known answers.
#include "trainer/rl/baselines.hpp"

#include <gtest/gtest.h>

#include "tests/trainer/rl/bandit.hpp"
#include "trainer/rl/mocpo.hpp"

namespace tacc::trainer {
namespace {

using testing::obs;

TEST(Baselines, ConjugateGradientSolvesASymmetricPositiveDefiniteSystem) {
  Eigen::MatrixXd M(3, 3);
  M << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  const Eigen::VectorXd b = Eigen::Vector3d(1, 2, 3);
  const Eigen::VectorXd x =
      conjugate_gradient([&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return M * v; }, b, 10);
  EXPECT_LT((M * x - b).norm(), 1e-9);
}

// F v against the Fisher matrix built from Jacobians by finite differences.
TEST(Baselines, FisherVectorProductIsExact) {
  auto policy = agent::GatePolicy::initial({agent::kObservationSize, 5, 2}, 3);
  // A policy away from p = 0.5 everywhere, so that p(1-p) varies.
  policy.mutable_actor().mutable_parameters() *= 40.0;
  std::vector<agent::Observation> os;
  Rng rng(4);
  for (int i = 0; i < 7; ++i) {
    agent::Observation o;
    for (int k = 0; k < agent::kObservationSize; ++k) o(k) = rng.uniform();
    os.push_back(o);
  }
  const int P = policy.actor().shape().num_parameters();
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(P, P);
  agent::Mlp::Workspace ws;
  const Eigen::VectorXd theta = policy.actor().parameters();
  for (const auto& o : os) {
    Eigen::VectorXd J(P);
    for (int j = 0; j < P; ++j) {
      const double h = 1e-6;
      policy.mutable_actor().mutable_parameters() = theta;
      policy.mutable_actor().mutable_parameters()(j) += h;
      const double up = policy.actor().forward(policy.normalize(o), ws);
      policy.mutable_actor().mutable_parameters()(j) -= 2 * h;
      const double down = policy.actor().forward(policy.normalize(o), ws);
      J(j) = (up - down) / (2 * h);
    }
    policy.mutable_actor().mutable_parameters() = theta;
    const double p = policy.transmit_probability(o);
    F += p * (1 - p) * J * J.transpose() / os.size();
  }
  policy.mutable_actor().mutable_parameters() = theta;
  const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(P, -1.0, 2.0);
  const Eigen::VectorXd Fv = bernoulli_fisher_product(policy, os, v);
  EXPECT_LT((Fv - F * v).norm(), 1e-5 * (1 + (F * v).norm()));
}

// CPO's cases with F = I, g = (1, 0), b = (0, 1), delta = 0.02 (trust region radius 0.2).
TEST(Baselines, CpoStepSolvesTheTrustRegionProblemInEachCase) {
  const Eigen::Vector2d g(1, 0), b(0, 1);
  const double delta = 0.02;
  // Violated by 0.05: the best point of the region with x2 <= -0.05 is (sqrt(0.04 - 0.0025),
  // -0.05).
  CpoStep s = cpo_step(g, b, 1, 0, 1, 0.05, delta);
  EXPECT_EQ(s.optim_case, 1);
  EXPECT_NEAR(s.x(0), std::sqrt(0.0375), 1e-6);
  EXPECT_NEAR(s.x(1), -0.05, 1e-6);
  // Satisfied with slack 0.05 that the TRPO step (0.2, 0) keeps: the constraint does not bind.
  s = cpo_step(g, b, 1, 0, 1, -0.05, delta);
  EXPECT_EQ(s.optim_case, 2);
  EXPECT_NEAR(s.x(0), 0.2, 1e-6);
  EXPECT_NEAR(s.x(1), 0.0, 1e-6);
  // Slack larger than the region: case 3, the TRPO step.
  s = cpo_step(g, b, 1, 0, 1, -0.5, delta);
  EXPECT_EQ(s.optim_case, 3);
  EXPECT_NEAR(s.x(0), 0.2, 1e-9);
  // Violated by more than the region can repair: recovery straight down the cost gradient.
  s = cpo_step(g, b, 1, 0, 1, 0.5, delta);
  EXPECT_EQ(s.optim_case, 0);
  EXPECT_NEAR(s.x(0), 0.0, 1e-9);
  EXPECT_NEAR(s.x(1), -0.2, 1e-6);
}

MocpoOptions options(Algorithm a) {
  MocpoOptions o;
  o.algorithm = a;
  o.actor = {agent::kObservationSize, 16, 2};
  o.critic = {agent::kObservationSize, 16, 2};
  o.actor_adam.learning_rate = 1e-3;
  o.critic_adam.learning_rate = 3e-3;
  o.entropy_coef = 0.0;
  o.baseline.entropy_coef = 0.0;
  o.baseline.max_kl = 0.02;
  o.seed = 11;
  return o;
}

// Unconstrained, reward x - 0.5: the optimum transmits exactly when x > 0.5.
void expect_threshold_learnt(Algorithm a, int iterations) {
  Mocpo m(options(a));
  Rng rng(5);
  for (int it = 0; it < iterations; ++it) m.update(m.prepare(testing::play(m, rng, 512, 0.5, 4)));
  EXPECT_GT(m.policy().transmit_probability(obs(0.9)), 0.8) << to_string(a);
  EXPECT_GT(m.policy().transmit_probability(obs(0.65)), 0.5) << to_string(a);
  EXPECT_LT(m.policy().transmit_probability(obs(0.35)), 0.5) << to_string(a);
  EXPECT_LT(m.policy().transmit_probability(obs(0.1)), 0.2) << to_string(a);
  EXPECT_EQ(m.lambda(), 0.0);
}

TEST(Baselines, A2poLearnsTheBanditsThreshold) { expect_threshold_learnt(Algorithm::kA2po, 150); }
TEST(Baselines, HatrpoLearnsTheBanditsThreshold) {
  expect_threshold_learnt(Algorithm::kHatrpo, 150);
}

// Reward x, cost 1, E[cost] <= 0.3: the constrained optimum transmits when x > 0.7.
TEST(Baselines, MacpoMeetsTheConstraintAtItsOptimum) {
  MocpoOptions o = options(Algorithm::kMacpo);
  o.cost_limit = 0.3;
  Mocpo m(o);
  Rng rng(6);
  double late_cost = 0.0;
  for (int it = 0; it < 400; ++it) {
    const UpdateStats st = m.update(m.prepare(testing::play(m, rng, 512, 0.0, 4)));
    if (it >= 350) late_cost += st.mean_cost / 50;
  }
  EXPECT_GT(m.policy().transmit_probability(obs(0.95)), 0.7);
  EXPECT_LT(m.policy().transmit_probability(obs(0.5)), 0.5);
  EXPECT_LT(m.policy().transmit_probability(obs(0.2)), 0.2);
  EXPECT_NEAR(late_cost, 0.3, 0.07);
}

}  // namespace
}  // namespace tacc::trainer
