// The MARL baselines of the paper's comparison (Fig. 4), as actor updates on the same gate, the
// same samples and the same critic and penalty networks as MOCPO (trainer/rl/mocpo.hpp; the
// algorithm is chosen with MocpoOptions::algorithm, trainer/rl/actor_update.hpp):
//
//  A2PO (Wang et al. 2023, "Order matters: agent-by-agent policy optimization"): agents are
//    updated one after another in a random order, each with PPO's clipped surrogate on its own
//    samples, its advantage weighted by the product M of the ratios of the agents updated
//    before it in the same joint step, M clipped to [1 - eps_M, 1 + eps_M] (the preceding-agent
//    off-policy correction);
//  HATRPO (Kuba et al. 2022, HARL): the same sequential scheme with a trust-region step per agent:
//    the natural gradient by conjugate gradient on exact Fisher-vector products (for the Bernoulli
//    gate F = E[J^T p(1-p) J], J = d logit / d theta), the step scaled to KL = delta, and a
//    backtracking line search that keeps the sampled KL under delta and the surrogate improving;
//  MACPO (Gu et al. 2023): HATRPO with the cost constraint per agent, solved as in CPO (Achiam et
//    al. 2017): the dual of max g'x s.t. x'Fx/2 <= delta, c + b'x <= 0 in its cases, and a
//    recovery step down the cost gradient when the constraint cannot be met within the region.
//
// The gate is one network shared by all agents (the paper's shared actor; the Policy file holds
// one). The sequential methods therefore update the shared parameters agent by agent, and the
// factor M of an agent's sample is the product of the ratios that the earlier agents' decisions of
// the same episode and frame had when those agents' updates ended. This is the parameter-sharing
// reading of the heterogeneous-agent updates; with one network per agent it is theirs exactly.
// Two consequences of the sharing, both stated where they act: an iteration's n agent steps
// share the trust region (each gets delta / n), and MACPO's constraint value seen by an agent
// includes the cost change of the steps before it (else n agents would each repair the same
// violation).
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <vector>

#include "agent/common/random.hpp"
#include "agent/gate/gate_policy.hpp"
#include "trainer/rl/adam.hpp"
#include "trainer/rl/sample.hpp"

namespace tacc::trainer {

struct BaselineOptions {
  // A2PO
  double clip = 0.2;          // the agent's own ratio
  double product_clip = 0.5;  // eps_M: M in [1 - eps_M, 1 + eps_M]
  int epochs = 4;
  int minibatch = 256;
  double entropy_coef = 0.01;
  // HATRPO / MACPO
  double max_kl = 0.01;  // delta
  int cg_iterations = 10;
  double cg_damping = 0.1;  // F + damping I
  int line_search_steps = 10;
  double backtrack = 0.5;
  size_t fvp_samples = 1024;  // samples per Fisher-vector product (a fixed random subset)
};

// Solves A x = b for a symmetric positive definite A given as a product, by conjugate gradient.
Eigen::VectorXd conjugate_gradient(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& A,
                                   const Eigen::VectorXd& b, int iterations,
                                   double residual_tol = 1e-10);

// F v for the Bernoulli gate over the given observations: mean over o of J(o)' p(1-p) J(o) v, with
// J(o) = d logit / d theta and p = P(transmit | o); exact (no finite differences).
Eigen::VectorXd bernoulli_fisher_product(const agent::GatePolicy& policy,
                                         const std::vector<agent::Observation>& observations,
                                         const Eigen::VectorXd& v);

// CPO's step from the dual (Achiam et al. 2017, appendix 10.2). Inputs: Finv_g = F^-1 g,
// Finv_b = F^-1 b, q = g'F^-1 g, r = g'F^-1 b, s = b'F^-1 b, c = the constraint's current value
// (J_c - c_sup; > 0 violated), delta the trust region. Cases: 0 infeasible (recovery:
// x = -sqrt(2 delta / s) F^-1 b), 1 and 2 the constraint binds, 3 the whole region is feasible
// (the TRPO step sqrt(2 delta / q) F^-1 g).
struct CpoStep {
  Eigen::VectorXd x;
  int optim_case = 3;
  double lambda = 0.0, nu = 0.0;
};
CpoStep cpo_step(const Eigen::VectorXd& Finv_g, const Eigen::VectorXd& Finv_b, double q, double r,
                 double s, double c, double delta);

// The sequential agent order of an iteration: every agent present in `samples`, shuffled.
std::vector<int> agent_order(const std::vector<Sample>& samples, Rng& rng);

// Actor updates (trainer/rl/a2po.cpp, trainer/rl/trust_region.cpp). `samples` have normalised
// advantages; `policy` is updated in place. `cost_gap` (MACPO) = J_c - c_sup in the samples'
// cost units per decision.
void a2po_update(agent::GatePolicy& policy, Adam& optimizer, const std::vector<Sample>& samples,
                 const BaselineOptions& o, Rng& rng, UpdateStats* stats);
void hatrpo_update(agent::GatePolicy& policy, const std::vector<Sample>& samples,
                   const BaselineOptions& o, Rng& rng, UpdateStats* stats);
void macpo_update(agent::GatePolicy& policy, const std::vector<Sample>& samples,
                  const BaselineOptions& o, double cost_gap, Rng& rng, UpdateStats* stats);

}  // namespace tacc::trainer
