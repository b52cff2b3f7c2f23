// Runs one in-process episode of a scenario with a policy, both given on the command line, and
// prints "frames=N converged=B bytes_per_frame=X": the installed libraries and headers suffice.
#include <cstdio>

#include "agent/gate/gate_policy.hpp"
#include "agent/scenario/scenario.hpp"
#include "trainer/env/inprocess.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: tacc_consumer SCENARIO POLICY\n");
    return 2;
  }
  auto file = tacc::agent::load_scenario_file(argv[1]);
  if (!file) {
    std::fprintf(stderr, "%s\n", file.error().message.c_str());
    return tacc::exit_code(file.error());
  }
  auto policy = tacc::agent::GatePolicy::load(argv[2]);
  if (!policy) {
    std::fprintf(stderr, "%s\n", policy.error().message.c_str());
    return tacc::exit_code(policy.error());
  }
  const auto ep = tacc::trainer::run_episode(*file, 1, *policy, /*greedy=*/true);
  std::printf("frames=%d converged=%d bytes_per_frame=%.2f\n", ep.frames, ep.converged ? 1 : 0,
              ep.bytes_per_frame);
  return 0;
}
