// The scenario of a tacc_channel or tacc_allocate run: a scenario file resolved with the run's
// seed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "agent/common/status.hpp"
#include "agent/scenario/scenario.hpp"

namespace tacc::channel {

struct RunScenario {
  agent::Scenario scenario;  // resolved
  uint64_t seed = 0;         // what it was resolved with
};

// Loads `path` and resolves it with `seed` (unset: the file's own). Errors name the file:
// kNotFound when it cannot be opened, kInvalidArgument when it does not parse or validate
// ("FILE: invalid scenario:\n" and the checks that failed).
Result<RunScenario> load_run_scenario(const std::string& path, std::optional<uint64_t> seed);

}  // namespace tacc::channel
