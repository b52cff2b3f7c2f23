// The actor update of one learner iteration, one unit per algorithm behind one interface. Mocpo
// (trainer/rl/mocpo.hpp) keeps what all of them share: the critic and the penalty network, GAE,
// lambda, the batch normalisation of the advantages, the minibatches, the actor's optimiser; it
// picks the update from MocpoOptions::algorithm:
//
//  mocpo   trainer/rl/mocpo_actor.cpp   PPO's clipped surrogate of the Lagrangian (eq. 14-15), on
//                                       the critics' minibatches;
//  a2po    trainer/rl/a2po.cpp          agent-by-agent clipped updates (baselines.hpp);
//  hatrpo  trainer/rl/trust_region.cpp  agent-by-agent trust-region steps;
//  macpo   trainer/rl/trust_region.cpp  the same with the cost constraint per agent.
#pragma once

#include <memory>
#include <vector>

#include "agent/common/random.hpp"
#include "agent/gate/gate_policy.hpp"
#include "trainer/rl/adam.hpp"
#include "trainer/rl/baselines.hpp"
#include "trainer/rl/minibatches.hpp"
#include "trainer/rl/sample.hpp"

namespace tacc::trainer {

// What an actor update works on; everything but the samples is updated in place.
struct ActorStep {
  agent::GatePolicy& policy;           // the shared actor (the gate)
  Adam& optimizer;                     // the actor's first-order optimiser, kept across iterations
  Rng& rng;                            // the learner's stream
  const std::vector<Sample>& samples;  // advantages normalised over the batch
  MinibatchSchedule& minibatches;      // the iteration's minibatches, shared with the critics
  double lambda;                       // after this iteration's dual step (0 unless uses_lambda())
  double cost_gap;  // (J_c - c_sup) / sd of the cost advantages: the constraint's value in the
                    // units of the normalised cost surrogate
};

// Immutable once built: one instance may serve any number of learners.
class ActorUpdate {
 public:
  virtual ~ActorUpdate() = default;
  // Whether the learner's Lagrange multiplier enters this update (MOCPO's); the others handle the
  // constraint themselves (MACPO) or not at all, and the learner keeps lambda at 0.
  virtual bool uses_lambda() const = 0;
  // One iteration's actor step. Sets the actor's part of `stats`: actor_loss, approx_kl, entropy.
  virtual void update(const ActorStep& step, UpdateStats& stats) const = 0;
};

// `clip`: PPO's epsilon; `entropy_coef`: the entropy bonus's weight.
std::shared_ptr<const ActorUpdate> mocpo_actor_update(double clip, double entropy_coef);
std::shared_ptr<const ActorUpdate> a2po_actor_update(const BaselineOptions& o);
std::shared_ptr<const ActorUpdate> hatrpo_actor_update(const BaselineOptions& o);
std::shared_ptr<const ActorUpdate> macpo_actor_update(const BaselineOptions& o);

}  // namespace tacc::trainer
