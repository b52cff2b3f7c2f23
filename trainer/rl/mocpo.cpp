#include "trainer/rl/mocpo.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "agent/gate/bernoulli.hpp"
#include "trainer/rl/actor_update.hpp"
#include "trainer/rl/minibatches.hpp"

namespace tacc::trainer {

namespace {

std::shared_ptr<const ActorUpdate> actor_update_for(const MocpoOptions& o) {
  switch (o.algorithm) {
    case Algorithm::kMocpo: return mocpo_actor_update(o.clip, o.entropy_coef);
    case Algorithm::kA2po: return a2po_actor_update(o.baseline);
    case Algorithm::kHatrpo: return hatrpo_actor_update(o.baseline);
    case Algorithm::kMacpo: return macpo_actor_update(o.baseline);
  }
  return mocpo_actor_update(o.clip, o.entropy_coef);
}

// The scratch of the const evaluations below, one per thread.
agent::Mlp::Workspace& scratch() {
  thread_local agent::Mlp::Workspace ws;
  return ws;
}

}  // namespace

Mocpo::Mocpo(const MocpoOptions& o)
    : o_(o),
      policy_(agent::GatePolicy::initial(o.actor, o.seed, o.feature_set)),
      critic_(o.critic),
      penalty_(o.critic),
      actor_opt_(o.actor.num_parameters(), o.actor_adam),
      critic_opt_(o.critic.num_parameters(), o.critic_adam),
      penalty_opt_(o.critic.num_parameters(), o.critic_adam),
      lambda_(o.constrained ? o.lambda_init : 0.0),
      integral_(lambda_),
      rng_(o.seed ^ 0x40C90),
      actor_update_(actor_update_for(o)) {
  critic_.initialize(o.seed + 1, 1.0);
  penalty_.initialize(o.seed + 2, 1.0);
}

double Mocpo::value(const agent::Observation& o) const {
  const Eigen::VectorXd x = policy_.normalize(o);
  return critic_.forward(x, scratch());
}

double Mocpo::cost_value(const agent::Observation& o) const {
  const Eigen::VectorXd x = policy_.normalize(o);
  return penalty_.forward(x, scratch());
}

double Mocpo::log_prob(const agent::Observation& o, bool action) const {
  const Eigen::VectorXd x = policy_.normalize(o);
  const double z = policy_.actor().forward(x, scratch());
  return agent::bernoulli::log_prob(z, action);
}

const char* to_string(EpisodeWeights w) {
  return w == EpisodeWeights::kEpisodes ? "episodes" : "decisions";
}

Result<EpisodeWeights> parse_episode_weights(const std::string& text) {
  if (text == "decisions") return EpisodeWeights::kDecisions;
  if (text == "episodes") return EpisodeWeights::kEpisodes;
  return Error::invalid_argument("expected decisions|episodes, got '" + text + "'");
}

namespace {

// The samples' episodes, each with the indices of its samples (in order of first appearance).
std::vector<std::vector<size_t>> by_episode(const std::vector<Sample>& samples) {
  std::vector<std::vector<size_t>> groups;
  std::vector<int> ids;
  for (size_t i = 0; i < samples.size(); ++i) {
    const auto at = std::find(ids.begin(), ids.end(), samples[i].episode);
    if (at == ids.end()) {
      ids.push_back(samples[i].episode);
      groups.push_back({i});
    } else {
      groups[at - ids.begin()].push_back(i);
    }
  }
  return groups;
}

// The samples' `field` at `indices` to mean 0 and standard deviation 1 among them (1e-8 keeps a
// constant field finite); returns the standard deviation used.
double standardise(std::vector<Sample>& samples, const std::vector<size_t>& indices,
                   double Sample::*field) {
  double mean = 0, sq = 0;
  for (size_t i : indices) mean += samples[i].*field;
  mean /= indices.size();
  for (size_t i : indices) sq += (samples[i].*field - mean) * (samples[i].*field - mean);
  const double sd = std::sqrt(sq / indices.size()) + 1e-8;
  for (size_t i : indices) samples[i].*field = (samples[i].*field - mean) / sd;
  return sd;
}

}  // namespace

void standardise_within_episodes(std::vector<Sample>& samples) {
  for (const std::vector<size_t>& g : by_episode(samples))
    standardise(samples, g, &Sample::advantage);
}

void weigh_episodes_alike(std::vector<Sample>& samples) {
  const std::vector<std::vector<size_t>> groups = by_episode(samples);
  for (const std::vector<size_t>& g : groups) {
    const double w = static_cast<double>(samples.size()) /
                     (static_cast<double>(groups.size()) * static_cast<double>(g.size()));
    for (size_t i : g) samples[i].advantage *= w;
  }
}

std::vector<Sample> Mocpo::prepare(const std::vector<std::vector<Step>>& trajectories) const {
  std::vector<Sample> out;
  for (const auto& traj : trajectories) {
    // GAE along every step of the trajectory; padded steps (pad aggregation) are states of the
    // chain, valued by the critics, but take no action and produce no sample.
    const size_t n = traj.size();
    std::vector<double> value(n), cost_value(n), adv(n), cadv(n);
    for (size_t i = 0; i < n; ++i) {
      const Decision& d = traj[i].decision;
      value[i] = traj[i].padded ? this->value(d.observation) : d.value;
      cost_value[i] = traj[i].padded ? this->cost_value(d.observation) : d.cost_value;
    }
    double next_adv = 0, next_cadv = 0;
    for (size_t i = n; i-- > 0;) {
      const Step& s = traj[i];
      const bool last = i + 1 == n;
      const double cost = s.padded ? 0.0 : s.decision.cost / o_.cost_scale;
      const double delta = s.reward + (last ? 0.0 : o_.gamma * value[i + 1]) - value[i];
      const double cdelta = cost + (last ? 0.0 : o_.gamma * cost_value[i + 1]) - cost_value[i];
      adv[i] = delta + (last ? 0.0 : o_.gamma * o_.gae_lambda * next_adv);
      cadv[i] = cdelta + (last ? 0.0 : o_.gamma * o_.gae_lambda * next_cadv);
      next_adv = adv[i];
      next_cadv = cadv[i];
    }
    for (size_t i = 0; i < n; ++i) {
      if (traj[i].padded) continue;
      const Decision& d = traj[i].decision;
      out.push_back({d.observation, d.action, d.log_prob, d.cost / o_.cost_scale, adv[i], cadv[i],
                     adv[i] + value[i], cadv[i] + cost_value[i], d.agent,
                     static_cast<int64_t>(d.episode) * 100'000'000 + d.frame, d.episode});
    }
  }
  return out;
}

double Mocpo::update_lambda(double mean_cost) {
  if (!o_.constrained || !actor_update_->uses_lambda()) return lambda_ = 0.0;
  // Projected dual ascent (eq. 18): grad d(lambda) = c_sup - J_c; lambda <- (lambda - lr grad)^+.
  // The ascent is the integral term; the proportional term (PID Lagrangian, Stooke, Achiam and
  // Abbeel 2020) answers a violation at once. Without it the policy overshoots while the integral
  // catches up, and the cost swings between none and everything with growing amplitude (seen on
  // the bandit of tests/trainer/rl/mocpo_test.cpp).
  integral_ = std::max(0.0, integral_ - o_.lambda_lr * (o_.cost_limit - mean_cost));
  lambda_ = std::max(0.0, integral_ + o_.lambda_kp * (mean_cost - o_.cost_limit));
  return lambda_;
}

UpdateStats Mocpo::update(std::vector<Sample> samples) {
  UpdateStats st;
  st.samples = static_cast<int>(samples.size());
  if (samples.empty()) return st;
  double jc = 0.0;  // J_c: mean (scaled) cost per decision
  for (const Sample& s : samples) jc += s.cost;
  jc /= samples.size();
  st.mean_cost = jc;
  update_lambda(jc);
  st.lambda = lambda_;

  // Normalise advantages over the batch.
  std::vector<size_t> all(samples.size());
  std::iota(all.begin(), all.end(), size_t{0});
  if (o_.episode_weights == EpisodeWeights::kEpisodes) standardise_within_episodes(samples);
  standardise(samples, all, &Sample::advantage);
  const double cost_sd = standardise(samples, all, &Sample::cost_advantage);
  if (o_.episode_weights == EpisodeWeights::kEpisodes) weigh_episodes_alike(samples);

  // The actor's step, then the critic and penalty regressions to their returns (eq. 16-17) on
  // the same minibatches. Whichever first needs the minibatches draws them from rng_.
  MinibatchSchedule minibatches(samples.size(), o_.epochs, o_.minibatch, rng_);
  // MACPO's constraint value in the units of the normalised cost surrogate.
  const double cost_gap = (jc - o_.cost_limit) / cost_sd;
  actor_update_->update({policy_, actor_opt_, rng_, samples, minibatches, lambda_, cost_gap}, st);

  const int C = o_.critic.num_parameters();
  Eigen::VectorXd gc(C), gp(C);
  agent::Mlp::Workspace wc, wp;
  minibatches.for_each_batch([&](std::span<const size_t> batch) {
    const double inv = 1.0 / batch.size();
    gc.setZero();
    gp.setZero();
    for (size_t i : batch) {
      const Sample& s = samples[i];
      const Eigen::VectorXd x = policy_.normalize(s.observation);
      const double v = critic_.forward(x, wc);
      critic_.backward(wc, 2 * (v - s.ret) * inv, gc);
      st.critic_loss += (v - s.ret) * (v - s.ret) * inv;
      const double cv = penalty_.forward(x, wp);
      penalty_.backward(wp, 2 * (cv - s.cost_ret) * inv, gp);
      st.penalty_loss += (cv - s.cost_ret) * (cv - s.cost_ret) * inv;
    }
    critic_opt_.step(critic_.mutable_parameters(), gc);
    penalty_opt_.step(penalty_.mutable_parameters(), gp);
  });
  st.critic_loss /= minibatches.batches();
  st.penalty_loss /= minibatches.batches();
  return st;
}

}  // namespace tacc::trainer
