// In-process training environments: whole episodes of the emulation (the same frame engine,
// TDMA channel and agent nodes as tacc_channel's virtual nodes) with the learned gate, returning
// the gate decisions and the shared reward of every frame.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "agent/common/status.hpp"
#include "agent/gate/gate_policy.hpp"
#include "agent/node/agent_node.hpp"
#include "agent/scenario/scenario.hpp"
#include "channel_emulator/engine/node_host.hpp"
#include "channel_emulator/metrics/ground_truth.hpp"
#include "trainer/rl/experience.hpp"

namespace tacc::trainer {

struct EpisodeOutcome {
  int num_agents = 0;               // of the episode's scenario
  std::vector<Decision> decisions;  // every gate decision of every agent (value fields unset)
  std::vector<double> reward;       // reward[f], f = 1..frames (eq. 3); reward[0] = 0
  int frames = 0;
  int convergence_frame = 0;  // t* (eq. 21), the episode length when censored
  bool converged = false;
  double conflict_ratio = 0.0;       // at the end (eq. 19)
  double mean_conflict_ratio = 0.0;  // eq. 19 averaged over the episode's frames
  double bytes_per_frame = 0.0;      // eq. 20
  // eq. 20's bytes split at t*: frames 1 to t* - 1 (every frame when censored) and t* to the
  // end. Where a gate saves: before convergence (fewer messages while the allocation settles)
  // or after it (fewer refreshes of a settled one).
  int64_t bytes_before_convergence = 0;
  int64_t bytes_after_convergence = 0;
  double mean_reward = 0.0;          // sum of reward over the episode
  double total_reward = 0.0;         // J (eq. 1) of the final allocation
};

// Runs one episode of `scenario` resolved with `episode_seed`, every node virtual, gated by
// `policy` (sampled, or greedy). Deterministic in its arguments. Thread-safe, also for one policy
// shared by several threads (`policy` must outlive the call). The per-frame reward: eq3 is the
// paper's (the decrease of sum_j Delta p_j); conflicts is -sum_j Delta p_j itself, which charges
// every frame spent in conflict (so that time to convergence counts; eq. 3's episode sum telescopes
// to zero); conflict-share is minus eq. 19's conflict ratio, the conflicts as a share, so that
// episodes of a scenario family weigh alike whatever their swarm's size (with counts, the
// largest swarms' rewards dominate every batch). conflict-time is conflict-share minus 1 more in
// every frame with a conflict: its episode sum is about -(t* + the conflict share's sum), so a
// gate that leaves the last conflict standing pays for every frame of it, whatever the swarm's
// size (conflict-share charges a last conflict only 1/m per frame).
enum class RewardKind { kEq3, kConflicts, kConflictShare, kConflictTime };

// "eq3" | "conflicts" | "conflict-share" | "conflict-time" (the --reward names); parse_reward's error names the
// given text.
const char* to_string(RewardKind r);
Result<RewardKind> parse_reward(const std::string& text);

// One frame's shared reward under `kind` (what every agent's experience accrues): eq. 3's
// reward, minus the conflicts summed over agents, minus the conflict share, or minus the share
// and 1 more while any task is conflicted. The in-process episodes and SteppedEpisode (the
// Python env) both score through it.
double frame_reward(RewardKind kind, const channel::FrameTruth& t);

// The same episode under any gate (the gate's decisions are recorded only if gate.record).
// Thread-safe: a const policy is shared, never written (each node has its own workspace).
EpisodeOutcome run_gated_episode(const idl::Scenario& scenario, uint64_t episode_seed,
                                 const agent::GateOptions& gate, int episode_index = 0,
                                 RewardKind reward = RewardKind::kEq3);

EpisodeOutcome run_episode(const idl::Scenario& scenario, uint64_t episode_seed,
                           const agent::GatePolicy& policy, bool greedy, int episode_index = 0,
                           RewardKind reward = RewardKind::kEq3);

// The environment's side of an episode, whoever hosts the nodes (virtual nodes in this process,
// or tacc_agent processes over DDS): the frame engine to the end of `scenario` (resolved with
// `episode_seed`), the shared reward of every frame and the episode's metrics; `decisions` is
// left empty (the hosts own them).
EpisodeOutcome run_environment(const agent::Scenario& scenario, uint64_t episode_seed,
                               std::vector<std::unique_ptr<channel::NodeHost>> hosts,
                               RewardKind reward);

// Runs fn(i) for every i in [0, n) on `threads` threads, each index once, in no set order (the
// episodes of an iteration, of an evaluation, of a benchmark).
void parallel_for(int n, int threads, const std::function<void(int)>& fn);

// The training episode's seed: iteration `iteration`, episode `e` of the run seeded `seed`
// (disjoint from the evaluation seeds, which are small).
uint64_t training_episode_seed(uint64_t seed, int iteration, int e);

}  // namespace tacc::trainer
