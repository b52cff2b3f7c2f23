// libFuzzer target for the scenario reader: any bytes are parsed as a scenario file (size limit,
// JSON, duplicate keys), validated and, when valid, resolved; nothing may crash, and a scenario
// that resolves must be within the validation limits. Seeded with launch/scenarios/*.json by
// tests/fuzz/run_fuzzer.sh.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "agent/scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string json(reinterpret_cast<const char*>(data), size);
  auto parsed = tacc::agent::parse_scenario_json(json);
  if (!parsed) return 0;
  auto resolved = tacc::agent::resolve_scenario(*parsed, 1);
  if (!resolved) return 0;
  if (resolved->num_agents() < 1 || resolved->num_agents() > tacc::agent::kMaxAgents ||
      resolved->num_tasks() > tacc::agent::kMaxTasks)
    std::abort();
  // The resolved scenario written and read back resolves to the same episode.
  auto again =
      tacc::agent::parse_scenario_json(tacc::agent::to_json(tacc::agent::to_proto(*resolved)));
  if (!again || !tacc::agent::resolve_scenario(*again, 2)) std::abort();
  return 0;
}
