// Scenarios like the shipped swarm_30uav.json with more UAVs: its map, channel and episode, its
// agent and task regions (all agents start in one strip, all tasks lie in the rest of the map),
// `agents` UAVs and `tasks` tasks. For the start-up test and benchmark.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "agent/common/json_output.hpp"
#include "agent/common/status.hpp"
#include "agent/scenario/scenario.hpp"

namespace tacc::testing {

inline Result<std::filesystem::path> write_big_swarm(const std::string& source_dir, int agents,
                                                     int tasks, const std::filesystem::path& out) {
  auto file = agent::load_scenario_file(source_dir + "/launch/scenarios/swarm_30uav.json");
  if (!file) return file.error();
  idl::Scenario s = *file;
  const idl::Agent agent0 = s.agents(0);
  const idl::Task task0 = s.tasks(0);
  s.clear_agents();
  s.clear_tasks();
  for (int a = 0; a < agents; ++a) {
    idl::Agent* x = s.add_agents();
    *x = agent0;
    x->set_id(a);
  }
  for (int t = 0; t < tasks; ++t) {
    idl::Task* x = s.add_tasks();
    *x = task0;
    x->set_id(t);
  }
  s.set_name("swarm_" + std::to_string(agents) + "uav");
  std::ofstream(out) << to_json_file_text(s);
  if (!std::filesystem::exists(out)) return Error::io_error("cannot write " + out.string());
  return out;
}

}  // namespace tacc::testing
