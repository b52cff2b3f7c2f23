// MOCPO (paper Algorithm 1, eq. 9-18): PPO with a Lagrangian transmission constraint.
//
//  - a shared actor (the gate: logit of P(transmit)), a central critic V(o) for the shared reward
//    and a penalty network V_c(o) for the cost (bytes transmitted), all agent::Mlp;
//  - GAE for reward and cost along each agent's (spliced) trajectory;
//  - actor loss (eq. 14-15), minimised:
//      (-E[min(w A, clip(w, 1-eps, 1+eps) A)] + lambda E[w A_c]) / (1 + lambda) - entropy_coef * H
//    with w = pi(a|o) / pi_old(a|o) and both advantages normalised over the batch (the division
//    by 1 + lambda keeps the step size independent of lambda);
//  - critic and penalty regression to their returns (eq. 16-17);
//  - lambda by projected dual ascent (eq. 18): I <- max(0, I + lr_lambda (J_c - c_sup)), plus a
//    proportional term: lambda = max(0, I + kp (J_c - c_sup)) (kp = 0 is eq. 18 alone); J_c the
//    mean (scaled) cost per decision of the batch, so c_sup is in bytes per decision divided by
//    cost_scale. The unconstrained variant keeps lambda at 0.
//
// Mocpo holds what every algorithm shares (the critic and penalty network, GAE, lambda, the
// minibatches, the actor's optimiser) and runs the actor update of MocpoOptions::algorithm: its
// own (trainer/rl/mocpo_actor.cpp) or a baseline's (trainer/rl/actor_update.hpp). Const methods
// may be called from several threads; update() and the setters need the object alone.
#pragma once

#include <memory>
#include <vector>

#include "agent/gate/gate_policy.hpp"
#include "agent/gate/mlp.hpp"
#include "trainer/rl/adam.hpp"
#include "trainer/rl/algorithm.hpp"
#include "trainer/rl/baselines.hpp"
#include "trainer/rl/experience.hpp"
#include "trainer/rl/sample.hpp"

namespace tacc::trainer {

// How the actor's loss weighs the samples of an iteration's episodes.
//   decisions: every decision alike (PPO's batch mean). A scenario family's largest swarms then
//     fill the batch: a 60-UAV episode of 400 frames has about 80 times the decisions of a 10-UAV
//     one of 30 frames, and its advantages (under a reward of about -t*) are larger too, so the
//     small swarms hardly shape the gate.
//   episodes: every episode alike. Each episode's reward advantages are standardised within it
//     (a frame saved counts relative to what that episode's decisions can change), and each
//     episode's samples carry the weight N / (E x n_e) in the reward term of the actor's loss
//     (N samples, E episodes, n_e of this episode's), so that the weights average 1. The cost
//     term stays per decision, as the constraint is (J_c and lambda's ascent use the batch mean;
//     weighting the cost advantages too pulled mostly on the small episodes' costs while lambda
//     answered the large ones', and the seeds agreed less: README, fifth training), as do the
//     critics' regressions and the entropy bonus. Known limits: a small episode's weight (about
//     20 for a 10-UAV episode among 60-UAV ones) meets Adam's gradient-norm clip; and the
//     baselines' per-agent trust-region steps are normalised, so that the weights mostly cancel
//     there (tacc_trainer's family default is episodes for mocpo only).
enum class EpisodeWeights { kDecisions, kEpisodes };
const char* to_string(EpisodeWeights w);
Result<EpisodeWeights> parse_episode_weights(const std::string& text);

struct MocpoOptions {
  // 2 x 32: inference 0.1-0.15 us per decision in single precision (2 x 64: 0.4 us), within the
  // 1 us budget for features plus inference; the gate's decision rule is simple enough.
  agent::MlpShape actor{agent::kObservationSize, 32, 2};
  agent::MlpShape critic{agent::kObservationSize, 64, 2};
  // The observation's feature set of the policy trained (a resumed run keeps its checkpoint's).
  agent::FeatureSet feature_set = agent::kLatestFeatureSet;
  double gamma = 0.99;
  double gae_lambda = 0.95;
  double clip = 0.2;
  double entropy_coef = 0.01;
  int epochs = 4;
  int minibatch = 256;
  AdamOptions actor_adam{3e-4};
  AdamOptions critic_adam{1e-3};
  double lambda_init = 0.0;
  double lambda_lr = 0.05;
  double lambda_kp = 10.0;  // per unit of (scaled) cost over c_sup
  double cost_limit = 0.0;  // c_sup, in the cost's units per decision
  bool constrained = true;  // false: MOCPO-unconstrained (lambda fixed at 0)
  double cost_scale = 1.0;  // costs are divided by this before entering the losses
  // How the actor's loss weighs an iteration's samples (--episode-weights).
  EpisodeWeights episode_weights = EpisodeWeights::kDecisions;
  uint64_t seed = 1;
  // The actor update: MOCPO's, or a baseline's (trainer/rl/baselines.hpp) on the same samples and
  // networks. The baselines keep lambda at 0 (MACPO handles its constraint in its own step).
  Algorithm algorithm = Algorithm::kMocpo;
  BaselineOptions baseline;
};

// EpisodeWeights::kEpisodes' two steps (Mocpo::update runs them around the batch's
// normalisation): each episode's reward advantages to mean 0 and standard deviation 1 within it;
// then each episode's reward advantages times N / (E x n_e) (the cost advantages unchanged).
void standardise_within_episodes(std::vector<Sample>& samples);
void weigh_episodes_alike(std::vector<Sample>& samples);

class ActorUpdate;

class Mocpo {
 public:
  explicit Mocpo(const MocpoOptions& options);

  agent::GatePolicy& policy() { return policy_; }
  const agent::GatePolicy& policy() const { return policy_; }
  const agent::Mlp& critic() const { return critic_; }
  const agent::Mlp& penalty() const { return penalty_; }
  double lambda() const { return lambda_; }
  void set_lambda(double l) { lambda_ = integral_ = l; }
  // For checkpoints: the integral part alone (lambda adds the proportional term).
  double lambda_integral() const { return integral_; }
  void set_lambda_state(double lambda, double integral) {
    lambda_ = lambda;
    integral_ = integral;
  }
  void set_cost_limit(double c_sup) { o_.cost_limit = c_sup; }
  const MocpoOptions& options() const { return o_; }

  // V(o), V_c(o) with the policy's normalisation.
  double value(const agent::Observation& o) const;
  double cost_value(const agent::Observation& o) const;
  // log pi(a | o).
  double log_prob(const agent::Observation& o, bool action) const;

  // GAE over trajectories (padded steps are dropped from the samples).
  std::vector<Sample> prepare(const std::vector<std::vector<Step>>& trajectories) const;
  // The dual step alone (eq. 18), returns the new lambda.
  double update_lambda(double mean_cost);
  // One MOCPO iteration on the samples: lambda, then epochs of minibatch actor, critic and
  // penalty updates.
  UpdateStats update(std::vector<Sample> samples);

  // Parameters of all three networks, the optimisers and the minibatch stream, for checkpoints.
  agent::Mlp& mutable_critic() { return critic_; }
  agent::Mlp& mutable_penalty() { return penalty_; }
  const Adam& actor_optimizer() const { return actor_opt_; }
  const Adam& critic_optimizer() const { return critic_opt_; }
  const Adam& penalty_optimizer() const { return penalty_opt_; }
  Adam& mutable_actor_optimizer() { return actor_opt_; }
  Adam& mutable_critic_optimizer() { return critic_opt_; }
  Adam& mutable_penalty_optimizer() { return penalty_opt_; }
  const Rng& rng() const { return rng_; }
  void set_rng(const Rng& rng) { rng_ = rng; }

 private:
  MocpoOptions o_;
  agent::GatePolicy policy_;
  agent::Mlp critic_, penalty_;
  Adam actor_opt_, critic_opt_, penalty_opt_;
  double lambda_;
  double integral_;  // the integral (dual ascent) part of lambda
  Rng rng_;
  std::shared_ptr<const ActorUpdate> actor_update_;  // of o_.algorithm
};

}  // namespace tacc::trainer
