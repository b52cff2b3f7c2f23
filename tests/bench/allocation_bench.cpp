// tacc_bench_allocation: wall time per step and steps to convergence of CBBA and ACBBA over the
// ideal medium, for 10, 30 and 100 agents with twice as many tasks (random scenarios, map side
// growing with sqrt(n) so that density stays that of 10 agents on 4 km). A benchmark, not a
// test: it prints figures and asserts nothing. "B/step run" is the bytes of the steps simulated
// over their number (until the run settles and stops); "eq.20 B/step" is the paper's overhead
// over the 2000-step episode (channel_emulator/metrics/allocation_metrics.hpp).
//   tacc_bench_allocation [--seeds N] [--agents 10,30,100] [--distance path|start]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "agent/common/cli_flags.hpp"
#include "agent/scenario/scenario_generator.hpp"
#include "channel_emulator/engine/allocation_runner.hpp"

int main(int argc, char** argv) {
  using namespace tacc;
  auto flags = Flags::parse(argc, argv, {"seeds", "agents", "distance"});
  if (!flags) {
    std::fprintf(stderr, "tacc_bench_allocation: %s\n", flags.error().message.c_str());
    return 2;
  }
  auto seeds = flags->get_int("seeds", 5, 1, 1000);
  if (!seeds) {
    std::fprintf(stderr, "tacc_bench_allocation: %s\n", seeds.error().message.c_str());
    return 2;
  }
  const std::string distance = flags->get_or("distance", "path");
  if (distance != "path" && distance != "start") {
    std::fprintf(stderr, "tacc_bench_allocation: --distance: must be path or start, got '%s'\n",
                 distance.c_str());
    return 2;
  }
  std::vector<int> sizes;
  std::stringstream list(flags->get_or("agents", "10,30,100"));
  for (std::string item; std::getline(list, item, ',');) sizes.push_back(std::stoi(item));

  std::printf("%-6s %7s %6s %10s %11s %8s %12s %13s %11s %9s %8s\n", "algo", "agents", "tasks",
              "ms/step", "t* (steps)", "settled", "B/step run", "eq.20 B/step", "peak slots",
              "conflict", "reward");
  for (int n : sizes) {
    for (auto algo : {channel::AllocationAlgorithm::kCbba, channel::AllocationAlgorithm::kAcbba}) {
      double wall = 0, conv = 0, settled = 0, bytes = 0, eq20 = 0, conflicts = 0, peak = 0;
      double reward = 0;
      long steps = 0;
      for (int64_t seed = 1; seed <= *seeds; ++seed) {
        agent::GeneratorOptions g;
        g.num_agents = n;
        g.num_tasks = 2 * n;
        g.side_m = 4000.0 * std::sqrt(n / 10.0);
        g.seed = static_cast<uint64_t>(seed);
        g.episode_frames = 2000;
        auto file = agent::generate_scenario(g);
        file.mutable_reward()->set_distance(distance);
        auto s = agent::resolve_scenario(file, g.seed);
        if (!s) {
          std::fprintf(stderr, "%s\n", s.error().message.c_str());
          return 1;
        }
        channel::IdealMedium medium(n);
        channel::RunOptions o;
        o.algorithm = algo;
        const auto t0 = std::chrono::steady_clock::now();
        const auto r = channel::run_allocation(*s, medium, o);
        wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        steps += r.steps_run;
        conv += r.convergence_step;
        settled += r.settled_step;
        int64_t run_bytes = 0;
        for (const auto& step : r.steps) run_bytes += step.bytes;
        bytes += static_cast<double>(run_bytes) / r.steps_run;
        eq20 += r.overhead_bytes_per_step;
        reward += r.quality.total_reward;
        conflicts += r.quality.conflict_ratio;
        peak += r.peak_slots_per_step;
      }
      const double k = static_cast<double>(*seeds);
      std::printf("%-6s %7d %6d %10.3f %11.1f %8.1f %12.0f %13.1f %11.0f %9.3f %8.3f\n",
                  channel::to_string(algo).c_str(), n, 2 * n, 1e3 * wall / steps, conv / k,
                  settled / k, bytes / k, eq20 / k, peak / k, conflicts / k, reward / k);
      std::fflush(stdout);
    }
  }
  return 0;
}
