// Scenario families (idl/scenario_family.proto in JSON): ranges from which one scenario is drawn
// per episode seed, so that a gate is trained over swarm sizes, maps and channels rather than on
// one scenario (tacc_trainer --family FILE).
//
// A drawn scenario has swarm_30uav.json's layout scaled to its map: n agents start in a strip
// along the south edge (the southern sixth of the map), m = round(n * tasks_per_agent) tasks are
// placed uniformly in the rest; the obstacles are quadrilaterals and the interference zones
// circles with uniformly drawn centres; every range is drawn uniformly, integers with both ends
// included, each on its own unless channel_correlation makes the loss parameters move together
// (idl/scenario_family.proto says which and how; each stays uniform over its range). Agent
// starts and task positions are regions, drawn by resolve_scenario with the episode seed as for
// any scenario file; everything else is drawn here from the stream (seed,
// streams::kScenarioFamily), and with channel_correlation > 0 the loss parameters from the
// stream (seed, {streams::kScenarioFamily, 1}). A draw is therefore deterministic in (family,
// seed), and a family with min == max everywhere gives one scenario (up to the positions).
#pragma once

#include <cstdint>
#include <string>

#include "agent/common/status.hpp"
#include "idl/scenario.pb.h"
#include "idl/scenario_family.pb.h"

namespace tacc::agent {

// Largest family file (a family is a few hundred bytes).
inline constexpr size_t kMaxFamilyFileBytes = 64u << 10;

// The shared values a family gives 0 for: swarm_30uav.json's.
inline constexpr double kFamilyDefaultSpeedMps = 25.0;
inline constexpr uint32_t kFamilyDefaultCapacity = 3;
inline constexpr double kFamilyDefaultServiceTimeS = 20.0;
inline constexpr double kFamilyDefaultDiscount = 0.995;

// Reads a JSON family file. Errors name the file and the problem: not_found; invalid_argument for
// a file over kMaxFamilyFileBytes, bad JSON, an unknown field, a key given twice, or a range that
// check_family refuses.
Result<idl::ScenarioFamily> load_family_file(const std::string& path);
Result<idl::ScenarioFamily> parse_family_json(const std::string& json);

// Checks every range (min <= max, both within the bounds in idl/scenario_family.proto) and the
// episode length; all problems are reported, one per line, each naming the field
// ("agents: max 80 must be in [2, 64]").
Status check_family(const idl::ScenarioFamily& family);

// The scenario drawn for `seed` (a checked family; the result passes validate_scenario).
idl::Scenario sample_family(const idl::ScenarioFamily& family, uint64_t seed);

}  // namespace tacc::agent
