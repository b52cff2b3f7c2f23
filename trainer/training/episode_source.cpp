#include "trainer/training/episode_source.hpp"

namespace tacc::trainer {

InProcessEpisodes::InProcessEpisodes(const idl::Scenario& scenario, uint64_t seed, int threads,
                                     RewardKind reward)
    : InProcessEpisodes(EpisodeScenarios::fixed(scenario), seed, threads, reward) {}

InProcessEpisodes::InProcessEpisodes(EpisodeScenarios scenarios, uint64_t seed, int threads,
                                     RewardKind reward)
    : scenarios_(std::move(scenarios)), seed_(seed), threads_(threads), reward_(reward) {}

Status InProcessEpisodes::run_iteration(const agent::GatePolicy& policy, int iteration,
                                        std::vector<EpisodeOutcome>& episodes) {
  parallel_for(static_cast<int>(episodes.size()), threads_, [&](int e) {
    const uint64_t episode_seed = training_episode_seed(seed_, iteration, e);
    episodes[e] = run_episode(scenarios_.at(episode_seed), episode_seed, policy, false, e, reward_);
  });
  return {};
}

}  // namespace tacc::trainer
