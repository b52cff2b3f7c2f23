// The actor updates behind ActorUpdate, one step each on a batch whose answer is known.
#include "trainer/rl/actor_update.hpp"

#include <gtest/gtest.h>

#include "agent/gate/bernoulli.hpp"
#include "tests/trainer/rl/bandit.hpp"
#include "trainer/rl/algorithm.hpp"
#include "trainer/rl/mocpo.hpp"

namespace tacc::trainer {
namespace {

using testing::obs;

TEST(Algorithm, NamesParseBackAndOthersAreRefused) {
  for (Algorithm a : {Algorithm::kMocpo, Algorithm::kA2po, Algorithm::kHatrpo, Algorithm::kMacpo}) {
    auto back = parse_algorithm(to_string(a));
    ASSERT_TRUE(back.ok()) << to_string(a);
    EXPECT_EQ(*back, a);
  }
  EXPECT_FALSE(parse_algorithm("ppo").ok());
  EXPECT_EQ(parse_algorithm("MOCPO").error().code, Code::kInvalidArgument);
}

TEST(ActorUpdate, OnlyMocposUsesTheLearnersLambda) {
  const BaselineOptions b;
  EXPECT_TRUE(mocpo_actor_update(0.2, 0.0)->uses_lambda());
  EXPECT_FALSE(a2po_actor_update(b)->uses_lambda());
  EXPECT_FALSE(hatrpo_actor_update(b)->uses_lambda());
  EXPECT_FALSE(macpo_actor_update(b)->uses_lambda());
  // The baselines leave lambda at 0 whatever the options ask for.
  MocpoOptions o;
  o.algorithm = Algorithm::kA2po;
  o.lambda_init = 3.0;
  Mocpo m(o);
  EXPECT_EQ(m.update_lambda(10.0), 0.0);
  o.algorithm = Algorithm::kMocpo;
  Mocpo mocpo(o);
  EXPECT_GT(mocpo.update_lambda(10.0), 0.0);
}

// Two agents, 256 decisions each at x in {0.2, 0.8}: transmitting at 0.8 and holding back at 0.2
// had positive (normalised) advantages, the other actions negative ones. Every update moves
// P(transmit) up at 0.8 and down at 0.2.
std::vector<Sample> batch(const agent::GatePolicy& policy) {
  std::vector<Sample> out;
  Rng rng(3);
  for (int i = 0; i < 512; ++i) {
    Sample s;
    const double x = i % 4 < 2 ? 0.2 : 0.8;
    s.observation = obs(x);
    s.action = i % 2 == 0;
    agent::Mlp::Workspace ws;
    const double z = policy.actor().forward(policy.normalize(s.observation), ws);
    s.log_prob = agent::bernoulli::log_prob(z, s.action);
    s.advantage = (s.action == (x > 0.5)) ? 1.0 : -1.0;
    s.cost_advantage = 0.0;
    s.agent = i % 2;
    s.joint = i / 2;
    out.push_back(s);
  }
  return out;
}

TEST(ActorUpdate, EachUpdateFollowsTheAdvantages) {
  BaselineOptions b;
  b.entropy_coef = 0.0;
  b.max_kl = 0.02;
  const std::vector<std::pair<const char*, std::shared_ptr<const ActorUpdate>>> updates = {
      {"mocpo", mocpo_actor_update(0.2, 0.0)},
      {"a2po", a2po_actor_update(b)},
      {"hatrpo", hatrpo_actor_update(b)},
      {"macpo", macpo_actor_update(b)}};
  for (const auto& [name, update] : updates) {
    const agent::MlpShape shape{agent::kObservationSize, 16, 2};
    agent::GatePolicy policy = agent::GatePolicy::initial(shape, 1);
    Adam adam(shape.num_parameters(), AdamOptions{1e-2});
    Rng rng(4);
    const std::vector<Sample> samples = batch(policy);
    MinibatchSchedule minibatches(samples.size(), 4, 128, rng);
    const double high = policy.transmit_probability(obs(0.8));
    const double low = policy.transmit_probability(obs(0.2));
    UpdateStats st;
    update->update({policy, adam, rng, samples, minibatches, 0.0, -1.0}, st);
    EXPECT_GT(policy.transmit_probability(obs(0.8)), high) << name;
    EXPECT_LT(policy.transmit_probability(obs(0.2)), low) << name;
  }
}

// MOCPO's Lagrangian: with a large lambda and transmissions that cost (positive cost advantage),
// the same batch makes transmitting less likely everywhere.
TEST(ActorUpdate, MocposLambdaWeighsTheCostAdvantage) {
  const agent::MlpShape shape{agent::kObservationSize, 16, 2};
  agent::GatePolicy policy = agent::GatePolicy::initial(shape, 1);
  std::vector<Sample> samples = batch(policy);
  for (Sample& s : samples) s.cost_advantage = s.action ? 1.0 : -1.0;
  Adam adam(shape.num_parameters(), AdamOptions{1e-2});
  Rng rng(4);
  MinibatchSchedule minibatches(samples.size(), 4, 128, rng);
  const double high = policy.transmit_probability(obs(0.8));
  UpdateStats st;
  mocpo_actor_update(0.2, 0.0)->update({policy, adam, rng, samples, minibatches, 20.0, 0.0}, st);
  EXPECT_LT(policy.transmit_probability(obs(0.8)), high);
  EXPECT_LT(policy.transmit_probability(obs(0.2)), high);
}

}  // namespace
}  // namespace tacc::trainer
