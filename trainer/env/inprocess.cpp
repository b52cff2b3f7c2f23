#include "trainer/env/inprocess.hpp"

#include <algorithm>
#include <atomic>
#include <memory>
#include <thread>

#include "channel_emulator/engine/frame_engine.hpp"
#include "channel_emulator/engine/node_host.hpp"
#include "channel_emulator/metrics/episode_metrics.hpp"
#include "trainer/env/stepped.hpp"

namespace tacc::trainer {

const char* to_string(RewardKind r) {
  switch (r) {
    case RewardKind::kEq3: return "eq3";
    case RewardKind::kConflicts: return "conflicts";
    case RewardKind::kConflictShare: return "conflict-share";
    case RewardKind::kConflictTime: return "conflict-time";
  }
  return "conflicts";
}

Result<RewardKind> parse_reward(const std::string& text) {
  if (text == "eq3") return RewardKind::kEq3;
  if (text == "conflicts") return RewardKind::kConflicts;
  if (text == "conflict-share") return RewardKind::kConflictShare;
  if (text == "conflict-time") return RewardKind::kConflictTime;
  return Error::invalid_argument("must be eq3, conflicts, conflict-share or conflict-time, got '" +
                                 text + "'");
}

double frame_reward(RewardKind kind, const channel::FrameTruth& t) {
  switch (kind) {
    case RewardKind::kEq3: return t.reward;
    case RewardKind::kConflicts: return -t.summed_conflicts;
    case RewardKind::kConflictShare: return -t.conflict_ratio;
    case RewardKind::kConflictTime: return -t.conflict_ratio - (t.conflicted_tasks > 0 ? 1.0 : 0.0);
  }
  return 0.0;
}

namespace {
// The episode with a gate whose policy this call owns.
EpisodeOutcome run_private_gate(const idl::Scenario& file, uint64_t episode_seed,
                                const agent::GateOptions& gate, int episode_index,
                                RewardKind reward_kind);
}  // namespace

EpisodeOutcome run_episode(const idl::Scenario& file, uint64_t episode_seed,
                           const agent::GatePolicy& policy, bool greedy, int episode_index,
                           RewardKind reward_kind) {
  agent::GateOptions gate;
  gate.kind = agent::GateKind::kPolicy;
  // Borrowed, not copied: inference on a const GatePolicy writes only the caller's workspace (each
  // node's gate has its own), so one policy serves every episode of every thread.
  gate.policy = std::shared_ptr<const agent::GatePolicy>(std::shared_ptr<void>(), &policy);
  gate.greedy = greedy;
  gate.record = true;
  return run_private_gate(file, episode_seed, gate, episode_index, reward_kind);
}

EpisodeOutcome run_gated_episode(const idl::Scenario& file, uint64_t episode_seed,
                                 const agent::GateOptions& gate, int episode_index,
                                 RewardKind reward_kind) {
  return run_private_gate(file, episode_seed, gate, episode_index, reward_kind);
}

namespace {

EpisodeOutcome run_private_gate(const idl::Scenario& file, uint64_t episode_seed,
                                const agent::GateOptions& gate, int episode_index,
                                RewardKind reward_kind) {
  auto resolved = agent::resolve_scenario(file, episode_seed);
  if (!resolved) return {};
  const agent::Scenario& s = *resolved;
  std::vector<int> ids(s.num_agents());
  for (int a = 0; a < s.num_agents(); ++a) ids[a] = a;
  channel::VirtualHost nodes(s, ids, episode_seed, gate);
  std::vector<std::unique_ptr<channel::NodeHost>> hosts;
  hosts.push_back(std::make_unique<channel::BorrowedHost>(nodes));
  EpisodeOutcome out = run_environment(s, episode_seed, std::move(hosts), reward_kind);
  for (size_t i = 0; i < ids.size(); ++i)
    for (const agent::GateDecision& g : nodes.node(i).decisions()) {
      Decision d;
      d.episode = episode_index;
      d.agent = static_cast<int>(i);
      d.frame = g.frame;
      d.observation = g.observation;
      d.action = g.action;
      d.log_prob = g.log_prob;
      d.cost = g.bytes;
      d.by_rule = g.news_fits;
      out.decisions.push_back(d);
    }
  return out;
}

}  // namespace

EpisodeOutcome run_environment(const agent::Scenario& s, uint64_t episode_seed,
                               std::vector<std::unique_ptr<channel::NodeHost>> hosts,
                               RewardKind reward_kind) {
  EpisodeOutcome out;
  out.num_agents = s.num_agents();
  channel::EngineOptions eo;
  eo.seed = episode_seed;
  channel::FrameEngine engine(s, eo, std::move(hosts));
  channel::EpisodeMetrics metrics(s, engine.frames());
  out.reward.push_back(0.0);
  double last_ratio = 0.0;
  idl::FrameRecord rec;  // one record reused: no per-frame allocation
  while (!engine.done()) {
    engine.step(&rec);
    const channel::FrameTruth& t = metrics.add(rec).truth;
    const double r = frame_reward(reward_kind, t);
    out.reward.push_back(r);
    out.mean_reward += r;
    last_ratio = t.conflict_ratio;
  }
  fill_outcome(metrics, engine.frames(), last_ratio, out);
  return out;
}

void parallel_for(int n, int threads, const std::function<void(int)>& fn) {
  std::atomic<int> next{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, threads); ++t)
    pool.emplace_back([&] {
      for (int i; (i = next++) < n;) fn(i);
    });
  for (auto& t : pool) t.join();
}

uint64_t training_episode_seed(uint64_t seed, int iteration, int e) {
  return 1'000'000 + seed * 100'000 + static_cast<uint64_t>(iteration) * 64 + e;
}

}  // namespace tacc::trainer
