// A2PO (baselines.hpp): agents in a random order, each with PPO's clipped surrogate on its own
// samples, its advantages weighted by the clipped factor M of the agents updated before it.
#include <algorithm>
#include <cmath>

#include "agent/gate/bernoulli.hpp"
#include "trainer/rl/actor_update.hpp"
#include "trainer/rl/baselines.hpp"
#include "trainer/rl/sequential.hpp"

namespace tacc::trainer {

namespace bernoulli = agent::bernoulli;

void a2po_update(agent::GatePolicy& policy, Adam& optimizer, const std::vector<Sample>& samples,
                 const BaselineOptions& o, Rng& rng, UpdateStats* stats) {
  auto groups = sequential::by_agent(samples);
  sequential::JointLogRatios joint_log_ratio;
  const int P = policy.actor().shape().num_parameters();
  Eigen::VectorXd g(P);
  agent::Mlp::Workspace ws;
  double kl_sum = 0, ent_sum = 0, loss_sum = 0;
  int n = 0, batches = 0;
  for (int a : agent_order(samples, rng)) {
    std::vector<size_t> idx = groups[a];
    std::vector<double> factor(samples.size(), 1.0);
    for (size_t i : idx)
      factor[i] = std::clamp(sequential::factor_of(samples[i], joint_log_ratio), 1 - o.product_clip,
                             1 + o.product_clip);
    for (int epoch = 0; epoch < o.epochs; ++epoch) {
      for (size_t i = idx.size(); i > 1; --i) std::swap(idx[i - 1], idx[rng.below(i)]);
      for (size_t start = 0; start < idx.size(); start += o.minibatch) {
        const size_t end = std::min(idx.size(), start + o.minibatch);
        const double inv = 1.0 / (end - start);
        g.setZero();
        for (size_t b = start; b < end; ++b) {
          const Sample& s = samples[idx[b]];
          const double z = policy.actor().forward(policy.normalize(s.observation), ws);
          const double p = bernoulli::sigmoid(z);
          const double logp = bernoulli::log_prob(z, s.action);
          const double ratio = std::exp(logp - s.log_prob);
          const double adv = factor[idx[b]] * s.advantage;
          const double unclipped = ratio * adv;
          const double clipped = std::clamp(ratio, 1 - o.clip, 1 + o.clip) * adv;
          const double dlogp_dz = (s.action ? 1.0 : 0.0) - p;
          double dloss_dz = 0.0;
          if (unclipped <= clipped) dloss_dz -= adv * ratio * dlogp_dz;
          dloss_dz -= o.entropy_coef * (-z * p * (1 - p));
          policy.actor().backward(ws, dloss_dz * inv, g);
          loss_sum += -std::min(unclipped, clipped) * inv;
          kl_sum += s.log_prob - logp;
          ent_sum += bernoulli::entropy(p);
          ++n;
        }
        optimizer.step(policy.mutable_actor().mutable_parameters(), g);
        ++batches;
      }
    }
    sequential::add_log_ratios(policy, samples, groups[a], &joint_log_ratio);
  }
  if (stats) {
    stats->actor_loss = batches ? loss_sum / batches : 0.0;
    stats->approx_kl = n ? kl_sum / n : 0.0;
    stats->entropy = n ? ent_sum / n : 0.0;
  }
}

namespace {

class A2poActorUpdate final : public ActorUpdate {
 public:
  explicit A2poActorUpdate(const BaselineOptions& o) : o_(o) {}
  bool uses_lambda() const override { return false; }
  void update(const ActorStep& step, UpdateStats& stats) const override {
    a2po_update(step.policy, step.optimizer, step.samples, o_, step.rng, &stats);
  }

 private:
  BaselineOptions o_;
};

}  // namespace

std::shared_ptr<const ActorUpdate> a2po_actor_update(const BaselineOptions& o) {
  return std::make_shared<const A2poActorUpdate>(o);
}

}  // namespace tacc::trainer
