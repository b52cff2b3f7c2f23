#include "trainer/env/episode_scenarios.hpp"

#include "agent/scenario/scenario_family.hpp"

namespace tacc::trainer {

EpisodeScenarios EpisodeScenarios::fixed(idl::Scenario scenario) {
  EpisodeScenarios e;
  e.fixed_ = std::move(scenario);
  return e;
}

EpisodeScenarios EpisodeScenarios::drawn_from(idl::ScenarioFamily family) {
  EpisodeScenarios e;
  e.is_family_ = true;
  e.family_ = std::move(family);
  return e;
}

idl::Scenario EpisodeScenarios::at(uint64_t episode_seed) const {
  return is_family_ ? agent::sample_family(family_, episode_seed) : fixed_;
}

}  // namespace tacc::trainer
