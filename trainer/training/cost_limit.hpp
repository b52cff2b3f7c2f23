// c_sup, the cost limit of the constrained policy optimisation (eq. 5-6), in kB per decision (the
// trainer's cost units: bytes / Mocpo's cost_scale of 1000): p_sup * E[bytes of a message]. p_sup
// is the largest transmission probability the TDMA frame carries: the slots per frame over the
// slots the swarm would ask for if every agent sent at every round (n agents, a round every ~c
// frames, c the mean compute time; a message takes ceil(8 * E[bytes] / MTU) slots), at most 1.
#pragma once

#include <cstdint>
#include <string>

#include "agent/gate/gate_policy.hpp"
#include "agent/scenario/scenario.hpp"
#include "trainer/env/inprocess.hpp"

namespace tacc::trainer {

struct CostLimit {
  double kb_per_decision = 0.0;  // c_sup
  std::string derivation;        // how it was found, one line for the user (no newline)
};

// The mean size in bytes of the messages sent in `episode` (0 if none was sent).
double mean_message_bytes(const EpisodeOutcome& episode);

// c_sup for `scenario` with messages of `mean_bytes` on average (eq. 5-6).
CostLimit supportable_cost_limit(const agent::Scenario& scenario, double mean_bytes);

// supportable_cost_limit with the mean message size of a warm-up episode: `file` resolved with
// seed + 999999 (a seed no training or evaluation episode uses) under `policy`, sampled.
// `scenario` is `file` resolved (the frame and the swarm size do not depend on the seed).
CostLimit derive_cost_limit(const idl::Scenario& file, const agent::Scenario& scenario,
                            uint64_t seed, const agent::GatePolicy& policy);

// --cost-before-tstar: multiplies by `weight` the cost of the decisions `episode` took before its
// t* (frames 1 to t* - 1; every decision of an unconverged episode), which the learner then
// charges against c_sup; the others keep their bytes. weight 1 changes nothing.
void weigh_cost_before_convergence(EpisodeOutcome& episode, double weight);

// A c_sup given as such; `source` says by whom ("--cost-limit-bytes").
CostLimit given_cost_limit(double kb_per_decision, const std::string& source);

}  // namespace tacc::trainer
