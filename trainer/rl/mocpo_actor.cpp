// MOCPO's actor update (eq. 14-15), minimised:
//   (-E[min(w A, clip(w, 1-eps, 1+eps) A)] + lambda E[w A_c]) / (1 + lambda) - entropy_coef * H
// with w = pi(a|o) / pi_old(a|o), one Adam step per minibatch of the shared schedule.
#include <algorithm>
#include <cmath>

#include "agent/gate/bernoulli.hpp"
#include "trainer/rl/actor_update.hpp"

namespace tacc::trainer {

namespace {

namespace bernoulli = agent::bernoulli;

class MocpoActorUpdate final : public ActorUpdate {
 public:
  MocpoActorUpdate(double clip, double entropy_coef) : clip_(clip), entropy_coef_(entropy_coef) {}

  bool uses_lambda() const override { return true; }

  void update(const ActorStep& step, UpdateStats& st) const override {
    agent::GatePolicy& policy = step.policy;
    const double lambda = step.lambda;
    Eigen::VectorXd ga(policy.actor().shape().num_parameters());
    agent::Mlp::Workspace wa;
    double kl_sum = 0, ent_sum = 0;
    int kl_n = 0;
    step.minibatches.for_each_batch([&](std::span<const size_t> batch) {
      const double inv = 1.0 / batch.size();
      ga.setZero();
      for (size_t i : batch) {
        const Sample& s = step.samples[i];
        const Eigen::VectorXd x = policy.normalize(s.observation);
        const double z = policy.actor().forward(x, wa);
        const double p = bernoulli::sigmoid(z);
        const double logp = bernoulli::log_prob(z, s.action);
        const double ratio = std::exp(logp - s.log_prob);
        const double dlogp_dz = (s.action ? 1.0 : 0.0) - p;
        // Clipped surrogate: gradient flows only where the unclipped term is the minimum.
        const double unclipped = ratio * s.advantage;
        const double clipped = std::clamp(ratio, 1 - clip_, 1 + clip_) * s.advantage;
        // The Lagrangian is divided by (1 + lambda) so that its scale stays that of one
        // normalised advantage whatever lambda is (as PPO-Lagrangian implementations do).
        const double scale = 1.0 / (1.0 + lambda);
        double dloss_dz = 0.0;
        if (unclipped <= clipped) dloss_dz -= scale * s.advantage * ratio * dlogp_dz;
        dloss_dz += scale * lambda * s.cost_advantage * ratio * dlogp_dz;  // + lambda E[w A_c]
        // Entropy of the Bernoulli: H = -p log p - (1-p) log(1-p); dH/dz = -z p (1-p).
        dloss_dz -= entropy_coef_ * (-z * p * (1 - p));
        policy.actor().backward(wa, dloss_dz * inv, ga);
        st.actor_loss +=
            scale * (-std::min(unclipped, clipped) + lambda * ratio * s.cost_advantage) * inv;
        kl_sum += s.log_prob - logp;
        ent_sum += bernoulli::entropy(p);
        ++kl_n;
      }
      step.optimizer.step(policy.mutable_actor().mutable_parameters(), ga);
    });
    st.actor_loss /= step.minibatches.batches();
    st.approx_kl = kl_n ? kl_sum / kl_n : 0.0;
    st.entropy = kl_n ? ent_sum / kl_n : 0.0;
  }

 private:
  double clip_;
  double entropy_coef_;
};

}  // namespace

std::shared_ptr<const ActorUpdate> mocpo_actor_update(double clip, double entropy_coef) {
  return std::make_shared<const MocpoActorUpdate>(clip, entropy_coef);
}

}  // namespace tacc::trainer
