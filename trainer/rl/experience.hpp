// Experience of the gate: one record per agent decision, and the three ways of turning the
// asynchronous decisions of a swarm into training trajectories (paper section III-B, Fig. 1).
//
// Rewards: the channel computes one shared reward per frame, reward[f] = S(f-1) - S(f) with
// S = sum_j Delta p_j (eq. 3-4): reward[f] is what the frame-f transition earned. A decision taken
// at frame f is followed by the transitions of frames f+1, f+2, ...
//
//  splice  (default, eq. 8): each agent's trajectory holds only its own decisions; the rewards of
//          the transitions from one of its decisions up to its next decision accrue to the earlier
//          one: decision at f_k gets sum_{f = f_k + 1}^{f_{k+1}} reward[f] (the last one up to the
//          end of the episode).
//  pad     (Fig. 1b): the swarm's decision frames form one synchronous grid; at a grid frame where
//          an agent did not decide it gets a padded step (its last observation, no action, no
//          cost); every step gets the rewards from its grid frame to the next one. Padded steps
//          are steps of the trajectory for GAE (one discount per grid step, bootstrapped through
//          the padded states' values) but not samples of the policy loss.
//  discard (Fig. 1c): each agent keeps its own decisions but only the reward of the transition
//          right after each: decision at f_k gets reward[f_k + 1]; the rewards in between are lost.
#pragma once

#include <string>
#include <vector>

#include "agent/common/status.hpp"
#include "agent/gate/gate_policy.hpp"

namespace tacc::trainer {

struct Decision {
  int episode = 0;
  int agent = 0;
  int frame = 0;
  agent::Observation observation = agent::Observation::Zero();
  bool action = false;      // transmitted
  double log_prob = 0.0;    // of the action under the behaviour policy
  double value = 0.0;       // critic V(o)
  double cost_value = 0.0;  // penalty network V_c(o)
  double cost = 0.0;        // a * E: bytes the agent put on the channel at this decision
  // Sent by the news-fits rule (agent::GateDecision::news_fits), not by the network: no action
  // of the policy (no observation, no log-probability), so no sample of its update.
  bool by_rule = false;
};

struct Step {
  Decision decision;
  double reward = 0.0;  // shared reward accrued to this step
  bool padded = false;  // a placeholder of the pad aggregation
  bool last = false;    // the agent's last step of the episode
};

enum class Aggregation { kSplice, kPad, kDiscard };
const char* to_string(Aggregation a);
Result<Aggregation> parse_aggregation(const std::string& text);

// `decisions`: every decision of one episode (any order); `reward[f]` for f = 0..frames (index 0
// unused). Returns one trajectory per agent (num_agents), steps in frame order.
std::vector<std::vector<Step>> aggregate(const std::vector<Decision>& decisions,
                                         const std::vector<double>& reward, int num_agents,
                                         Aggregation how);

}  // namespace tacc::trainer
