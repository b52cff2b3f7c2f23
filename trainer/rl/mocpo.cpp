#include "trainer/rl/mocpo.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "trainer/rl/bernoulli.hpp"

namespace tacc::trainer {

using bernoulli::sigmoid;

Mocpo::Mocpo(const MocpoOptions& o)
    : o_(o),
      policy_(agent::GatePolicy::initial(o.actor, o.seed)),
      critic_(o.critic),
      penalty_(o.critic),
      actor_opt_(o.actor.num_parameters(), o.actor_adam),
      critic_opt_(o.critic.num_parameters(), o.critic_adam),
      penalty_opt_(o.critic.num_parameters(), o.critic_adam),
      lambda_(o.constrained ? o.lambda_init : 0.0),
      integral_(lambda_),
      rng_(o.seed ^ 0x40C90) {
  critic_.initialize(o.seed + 1, 1.0);
  penalty_.initialize(o.seed + 2, 1.0);
}

double Mocpo::value(const agent::Observation& o) const {
  const Eigen::VectorXd x = policy_.normalize(o);
  return critic_.forward(x, ws_);
}

double Mocpo::cost_value(const agent::Observation& o) const {
  const Eigen::VectorXd x = policy_.normalize(o);
  return penalty_.forward(x, ws_);
}

double Mocpo::log_prob(const agent::Observation& o, bool action) const {
  const Eigen::VectorXd x = policy_.normalize(o);
  const double z = policy_.actor().forward(x, ws_);
  return bernoulli::log_prob(z, action);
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
                     static_cast<int64_t>(d.episode) * 100'000'000 + d.frame});
    }
  }
  return out;
}

double Mocpo::update_lambda(double mean_cost) {
  if (!o_.constrained || o_.algorithm != Algorithm::kMocpo) return lambda_ = 0.0;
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
  auto normalise = [&](auto get) {
    double mean = 0, sq = 0;
    for (auto& s : samples) mean += get(s);
    mean /= samples.size();
    for (auto& s : samples) sq += (get(s) - mean) * (get(s) - mean);
    const double sd = std::sqrt(sq / samples.size()) + 1e-8;
    for (auto& s : samples) get(s) = (get(s) - mean) / sd;
    return sd;
  };
  normalise([](Sample& s) -> double& { return s.advantage; });
  const double cost_sd = normalise([](Sample& s) -> double& { return s.cost_advantage; });

  // A baseline's actor step first; the critic and penalty regressions below are shared.
  const bool mocpo_actor = o_.algorithm == Algorithm::kMocpo;
  switch (o_.algorithm) {
    case Algorithm::kMocpo: break;
    case Algorithm::kA2po: a2po_update(policy_, actor_opt_, samples, o_.baseline, rng_, &st); break;
    case Algorithm::kHatrpo: hatrpo_update(policy_, samples, o_.baseline, rng_, &st); break;
    case Algorithm::kMacpo:
      // The constraint's value in the units of the normalised cost surrogate.
      macpo_update(policy_, samples, o_.baseline, (jc - o_.cost_limit) / cost_sd, rng_, &st);
      break;
  }

  std::vector<size_t> order(samples.size());
  std::iota(order.begin(), order.end(), 0);
  const int P = o_.actor.num_parameters(), C = o_.critic.num_parameters();
  Eigen::VectorXd ga(P), gc(C), gp(C);
  agent::Mlp::Workspace wa, wc, wp;
  double kl_sum = 0, ent_sum = 0;
  int kl_n = 0;
  for (int epoch = 0; epoch < o_.epochs; ++epoch) {
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng_.below(i)]);
    for (size_t start = 0; start < order.size(); start += o_.minibatch) {
      const size_t end = std::min(order.size(), start + o_.minibatch);
      const double inv = 1.0 / (end - start);
      ga.setZero();
      gc.setZero();
      gp.setZero();
      for (size_t b = start; b < end; ++b) {
        const Sample& s = samples[order[b]];
        const Eigen::VectorXd x = policy_.normalize(s.observation);
        if (mocpo_actor) {
          const double z = policy_.actor().forward(x, wa);
          const double p = sigmoid(z);
          const double logp = bernoulli::log_prob(z, s.action);
          const double ratio = std::exp(logp - s.log_prob);
          const double dlogp_dz = (s.action ? 1.0 : 0.0) - p;
          // Clipped surrogate: gradient flows only where the unclipped term is the minimum.
          const double unclipped = ratio * s.advantage;
          const double clipped = std::clamp(ratio, 1 - o_.clip, 1 + o_.clip) * s.advantage;
          // The Lagrangian is divided by (1 + lambda) so that its scale stays that of one
          // normalised advantage whatever lambda is (as PPO-Lagrangian implementations do).
          const double scale = 1.0 / (1.0 + lambda_);
          double dloss_dz = 0.0;
          if (unclipped <= clipped) dloss_dz -= scale * s.advantage * ratio * dlogp_dz;
          dloss_dz += scale * lambda_ * s.cost_advantage * ratio * dlogp_dz;  // + lambda E[w A_c]
          // Entropy of the Bernoulli: H = -p log p - (1-p) log(1-p); dH/dz = -z p (1-p).
          dloss_dz -= o_.entropy_coef * (-z * p * (1 - p));
          policy_.actor().backward(wa, dloss_dz * inv, ga);
          st.actor_loss +=
              scale * (-std::min(unclipped, clipped) + lambda_ * ratio * s.cost_advantage) * inv;
          kl_sum += s.log_prob - logp;
          ent_sum += bernoulli::entropy(p);
          ++kl_n;
        }
        const double v = critic_.forward(x, wc);
        critic_.backward(wc, 2 * (v - s.ret) * inv, gc);
        st.critic_loss += (v - s.ret) * (v - s.ret) * inv;
        const double cv = penalty_.forward(x, wp);
        penalty_.backward(wp, 2 * (cv - s.cost_ret) * inv, gp);
        st.penalty_loss += (cv - s.cost_ret) * (cv - s.cost_ret) * inv;
      }
      if (mocpo_actor) actor_opt_.step(policy_.mutable_actor().mutable_parameters(), ga);
      critic_opt_.step(critic_.mutable_parameters(), gc);
      penalty_opt_.step(penalty_.mutable_parameters(), gp);
    }
  }
  const int batches =
      o_.epochs * static_cast<int>((samples.size() + o_.minibatch - 1) / o_.minibatch);
  st.critic_loss /= batches;
  st.penalty_loss /= batches;
  if (mocpo_actor) {
    st.actor_loss /= batches;
    st.approx_kl = kl_n ? kl_sum / kl_n : 0.0;
    st.entropy = kl_n ? ent_sum / kl_n : 0.0;
  }
  return st;
}

}  // namespace tacc::trainer
