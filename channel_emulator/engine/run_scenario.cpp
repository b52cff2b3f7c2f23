#include "channel_emulator/engine/run_scenario.hpp"

namespace tacc::channel {

Result<RunScenario> load_run_scenario(const std::string& path, std::optional<uint64_t> seed) {
  auto file = agent::load_scenario_file(path);
  if (!file) return file.error();
  RunScenario r;
  r.seed = seed.value_or(file->seed());
  auto resolved = agent::resolve_scenario(*file, r.seed);
  if (!resolved)
    return Error::invalid_argument(path + ": invalid scenario:\n" + resolved.error().message);
  r.scenario = std::move(*resolved);
  return r;
}

}  // namespace tacc::channel
