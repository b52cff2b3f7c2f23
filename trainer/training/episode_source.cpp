#include "trainer/training/episode_source.hpp"

namespace tacc::trainer {

InProcessEpisodes::InProcessEpisodes(const idl::Scenario& scenario, uint64_t seed, int threads,
                                     RewardKind reward)
    : scenario_(scenario), seed_(seed), threads_(threads), reward_(reward) {}

Status InProcessEpisodes::run_iteration(const agent::GatePolicy& policy, int iteration,
                                        std::vector<EpisodeOutcome>& episodes) {
  parallel_for(static_cast<int>(episodes.size()), threads_, [&](int e) {
    episodes[e] = run_episode(scenario_, training_episode_seed(seed_, iteration, e), policy, false,
                              e, reward_);
  });
  return {};
}

}  // namespace tacc::trainer
