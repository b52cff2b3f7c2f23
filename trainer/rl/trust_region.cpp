// HATRPO and MACPO (baselines.hpp): agent-by-agent trust-region steps on the shared gate, by
// conjugate gradient on exact Fisher-vector products, with CPO's step for MACPO's constraint.
#include <algorithm>
#include <cmath>
#include <limits>

#include "agent/gate/bernoulli.hpp"
#include "trainer/rl/actor_update.hpp"
#include "trainer/rl/baselines.hpp"
#include "trainer/rl/sequential.hpp"

namespace tacc::trainer {

namespace bernoulli = agent::bernoulli;
using bernoulli::sigmoid;

namespace {

// One agent's trust-region problem on the shared parameters.
struct TrustRegion {
  const agent::GatePolicy& policy;
  const std::vector<Sample>& samples;
  const std::vector<size_t>& idx;
  const std::vector<double>& factor;  // M of each sample of idx

  // mean_i M_i w_i(theta) X_i for X = advantage (cost = false) or cost advantage, and its gradient
  // at the current parameters.
  double surrogate(const agent::GatePolicy& p, bool cost) const {
    const std::vector<double> z = sequential::logits(p, samples, idx);
    double sum = 0.0;
    for (size_t i = 0; i < idx.size(); ++i) {
      const Sample& s = samples[idx[i]];
      const double w = std::exp(bernoulli::log_prob(z[i], s.action) - s.log_prob);
      sum += factor[i] * w * (cost ? s.cost_advantage : s.advantage);
    }
    return sum / idx.size();
  }
  Eigen::VectorXd gradient(bool cost) const {
    const int P = policy.actor().shape().num_parameters();
    Eigen::VectorXd g = Eigen::VectorXd::Zero(P);
    agent::Mlp::Workspace ws;
    for (size_t k = 0; k < idx.size(); ++k) {
      const Sample& s = samples[idx[k]];
      const double z = policy.actor().forward(policy.normalize(s.observation), ws);
      const double w = std::exp(bernoulli::log_prob(z, s.action) - s.log_prob);
      const double dlogp_dz = (s.action ? 1.0 : 0.0) - sigmoid(z);
      policy.actor().backward(
          ws, factor[k] * w * (cost ? s.cost_advantage : s.advantage) * dlogp_dz / idx.size(), g);
    }
    return g;
  }
  // Mean KL(pi_old || pi_new) over the agent's samples; `old_p` are P(transmit) under pi_old.
  double kl(const agent::GatePolicy& p, const std::vector<double>& old_p) const {
    const std::vector<double> z = sequential::logits(p, samples, idx);
    double sum = 0.0;
    for (size_t i = 0; i < idx.size(); ++i) sum += bernoulli::kl(old_p[i], sigmoid(z[i]));
    return sum / idx.size();
  }
};

std::vector<agent::Observation> fvp_subset(const std::vector<Sample>& samples,
                                           const std::vector<size_t>& idx, size_t n, Rng& rng) {
  std::vector<size_t> pick = idx;
  if (pick.size() > n) {
    for (size_t i = 0; i < n; ++i) std::swap(pick[i], pick[i + rng.below(pick.size() - i)]);
    pick.resize(n);
  }
  std::vector<agent::Observation> out;
  for (size_t i : pick) out.push_back(samples[i].observation);
  return out;
}

// The sequential trust-region methods: HATRPO (constrained = false) and MACPO.
void trust_region_update(agent::GatePolicy& policy, const std::vector<Sample>& samples,
                         const BaselineOptions& o, bool constrained, double cost_gap, Rng& rng,
                         UpdateStats* stats) {
  auto groups = sequential::by_agent(samples);
  sequential::JointLogRatios joint_log_ratio;
  double kl_sum = 0.0;
  int accepted = 0, agents = 0;
  const std::vector<int> order = agent_order(samples, rng);
  // One shared network: n agent steps of KL delta each would move it n times as far as one
  // agent's own policy moves in HATRPO; each step gets delta / n.
  const double delta = o.max_kl / std::max<size_t>(1, order.size());
  // MACPO: the constraint each agent sees includes what the earlier agents' steps changed.
  double c = cost_gap;
  for (int a : order) {
    const std::vector<size_t>& idx = groups[a];
    std::vector<double> factor(idx.size());
    for (size_t i = 0; i < idx.size(); ++i)
      factor[i] = sequential::factor_of(samples[idx[i]], joint_log_ratio);
    TrustRegion tr{policy, samples, idx, factor};
    const std::vector<double> z0 = sequential::logits(policy, samples, idx);
    std::vector<double> p0(z0.size());
    for (size_t i = 0; i < z0.size(); ++i) p0[i] = sigmoid(z0[i]);
    const auto obs = fvp_subset(samples, idx, o.fvp_samples, rng);
    auto F = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
      return bernoulli_fisher_product(policy, obs, v) + o.cg_damping * v;
    };
    const Eigen::VectorXd g = tr.gradient(false);
    if (!g.allFinite() || g.norm() < 1e-12) continue;
    const Eigen::VectorXd Finv_g = conjugate_gradient(F, g, o.cg_iterations);
    Eigen::VectorXd step;
    int optim_case = 3;
    if (constrained) {
      const Eigen::VectorXd b = tr.gradient(true);
      const Eigen::VectorXd Finv_b = conjugate_gradient(F, b, o.cg_iterations);
      const CpoStep cs =
          cpo_step(Finv_g, Finv_b, g.dot(Finv_g), g.dot(Finv_b), b.dot(Finv_b), c, delta);
      step = cs.x;
      optim_case = cs.optim_case;
    } else {
      const double q = g.dot(Finv_g);
      if (!(q > 0)) continue;
      step = std::sqrt(2 * delta / q) * Finv_g;
    }
    if (!step.allFinite()) continue;
    ++agents;
    const Eigen::VectorXd theta0 = policy.actor().parameters();
    const double L0 = tr.surrogate(policy, false);
    const double C0 = constrained ? tr.surrogate(policy, true) : 0.0;
    bool ok = false;
    double frac = 1.0;
    for (int k = 0; k < o.line_search_steps && !ok; ++k, frac *= o.backtrack) {
      policy.mutable_actor().mutable_parameters() = theta0 + frac * step;
      const double kl = tr.kl(policy, p0);
      const double improve = tr.surrogate(policy, false) - L0;
      // CPO asks for reward improvement only where the constraint does not bind (cases 2
      // and 3); a case-0 or case-1 step may trade reward for cost.
      bool accept = kl <= delta && (improve > 0 || optim_case <= 1);
      double cost_change = 0.0;
      if (constrained) {
        cost_change = tr.surrogate(policy, true) - C0;
        accept = accept && cost_change <= std::max(-c, 0.0);
      }
      if (accept) {
        ok = true;
        kl_sum += kl;
        c += cost_change;
      }
    }
    if (!ok) policy.mutable_actor().mutable_parameters() = theta0;
    accepted += ok;
    sequential::add_log_ratios(policy, samples, idx, &joint_log_ratio);
  }
  if (stats) {
    stats->approx_kl = accepted ? kl_sum / accepted : 0.0;
    stats->actor_loss =
        agents ? 1.0 - static_cast<double>(accepted) / agents : 0.0;  // rejected share
  }
}

}  // namespace

Eigen::VectorXd conjugate_gradient(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& A,
                                   const Eigen::VectorXd& b, int iterations, double residual_tol) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.size());
  Eigen::VectorXd r = b, p = b;
  double rr = r.dot(r);
  for (int i = 0; i < iterations && rr > residual_tol; ++i) {
    const Eigen::VectorXd Ap = A(p);
    const double pAp = p.dot(Ap);
    if (!(pAp > 0)) break;
    const double alpha = rr / pAp;
    x += alpha * p;
    r -= alpha * Ap;
    const double rr_new = r.dot(r);
    p = r + (rr_new / rr) * p;
    rr = rr_new;
  }
  return x;
}

Eigen::VectorXd bernoulli_fisher_product(const agent::GatePolicy& policy,
                                         const std::vector<agent::Observation>& observations,
                                         const Eigen::VectorXd& v) {
  const int P = policy.actor().shape().num_parameters();
  Eigen::VectorXd out = Eigen::VectorXd::Zero(P), J(P);
  agent::Mlp::Workspace ws;
  for (const agent::Observation& o : observations) {
    const double z = policy.actor().forward(policy.normalize(o), ws);
    const double p = sigmoid(z);
    J.setZero();
    policy.actor().backward(ws, 1.0, J);  // J = d logit / d theta
    out += (p * (1 - p) * J.dot(v)) * J;
  }
  return observations.empty() ? out : Eigen::VectorXd(out / observations.size());
}

CpoStep cpo_step(const Eigen::VectorXd& Finv_g, const Eigen::VectorXd& Finv_b, double q, double r,
                 double s, double c, double delta) {
  constexpr double eps = 1e-8;
  CpoStep out;
  const double B = 2 * delta - c * c / (s + eps);
  // The cost gradient is negligible, or the whole trust region satisfies the constraint: TRPO.
  if (s < eps || (c < 0 && B < 0)) {
    out.optim_case = 3;
    out.x = std::sqrt(2 * delta / (q + eps)) * Finv_g;
    return out;
  }
  if (c > 0 && B < 0) {  // no point of the region satisfies it: recover
    out.optim_case = 0;
    out.x = -std::sqrt(2 * delta / (s + eps)) * Finv_b;
    return out;
  }
  out.optim_case = c < 0 ? 2 : 1;
  const double A = q - r * r / (s + eps);
  auto proj = [](double x, double lo, double hi) { return std::max(lo, std::min(hi, x)); };
  const double inf = std::numeric_limits<double>::infinity();
  const double mid = r / (c == 0 ? eps : c);  // c = 0 takes the c >= 0 ranges below
  double la_lo, la_hi, lb_lo, lb_hi;
  if (c < 0) {
    la_lo = 0;
    la_hi = mid;
    lb_lo = mid;
    lb_hi = inf;
  } else {
    la_lo = mid;
    la_hi = inf;
    lb_lo = 0;
    lb_hi = mid;
  }
  la_lo = std::max(0.0, la_lo);
  lb_lo = std::max(0.0, lb_lo);
  const double lam_a = proj(std::sqrt(std::max(A, 0.0) / (B + eps)), la_lo, std::max(la_lo, la_hi));
  const double lam_b = proj(std::sqrt(q / (2 * delta)), lb_lo, std::max(lb_lo, lb_hi));
  const double f_a = -0.5 * (A / (lam_a + eps) + B * lam_a) - r * c / (s + eps);
  const double f_b = -0.5 * (q / (lam_b + eps) + 2 * delta * lam_b);
  out.lambda = f_a >= f_b ? lam_a : lam_b;
  out.nu = std::max(0.0, out.lambda * c - r) / (s + eps);
  out.x = (Finv_g - out.nu * Finv_b) / (out.lambda + eps);
  return out;
}

void hatrpo_update(agent::GatePolicy& policy, const std::vector<Sample>& samples,
                   const BaselineOptions& o, Rng& rng, UpdateStats* stats) {
  trust_region_update(policy, samples, o, false, 0.0, rng, stats);
}

void macpo_update(agent::GatePolicy& policy, const std::vector<Sample>& samples,
                  const BaselineOptions& o, double cost_gap, Rng& rng, UpdateStats* stats) {
  trust_region_update(policy, samples, o, true, cost_gap, rng, stats);
}

namespace {

// HATRPO (constrained = false) or MACPO.
class TrustRegionActorUpdate final : public ActorUpdate {
 public:
  TrustRegionActorUpdate(const BaselineOptions& o, bool constrained)
      : o_(o), constrained_(constrained) {}
  bool uses_lambda() const override { return false; }
  void update(const ActorStep& step, UpdateStats& stats) const override {
    if (constrained_)
      macpo_update(step.policy, step.samples, o_, step.cost_gap, step.rng, &stats);
    else
      hatrpo_update(step.policy, step.samples, o_, step.rng, &stats);
  }

 private:
  BaselineOptions o_;
  bool constrained_;
};

}  // namespace

std::shared_ptr<const ActorUpdate> hatrpo_actor_update(const BaselineOptions& o) {
  return std::make_shared<const TrustRegionActorUpdate>(o, false);
}

std::shared_ptr<const ActorUpdate> macpo_actor_update(const BaselineOptions& o) {
  return std::make_shared<const TrustRegionActorUpdate>(o, true);
}

}  // namespace tacc::trainer
