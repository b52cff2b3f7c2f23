// The scenario of each training or selection episode: one scenario file for every episode, or one
// drawn from a scenario family per episode seed (agent/scenario/scenario_family.hpp).
#pragma once

#include <cstdint>

#include "idl/scenario.pb.h"
#include "idl/scenario_family.pb.h"

namespace tacc::trainer {

class EpisodeScenarios {
 public:
  // Every episode runs `scenario` (resolved with its own seed, as always).
  static EpisodeScenarios fixed(idl::Scenario scenario);
  // Episode seed s runs sample_family(family, s) (a checked family).
  static EpisodeScenarios drawn_from(idl::ScenarioFamily family);

  bool is_family() const { return is_family_; }
  // The scenario file of the episode seeded `episode_seed`.
  idl::Scenario at(uint64_t episode_seed) const;

 private:
  bool is_family_ = false;
  idl::Scenario fixed_;
  idl::ScenarioFamily family_;
};

}  // namespace tacc::trainer
