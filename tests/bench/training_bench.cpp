// Training throughput: agent decisions per second collected for the trainer, in-process (the
// episodes on 1 and on 2 threads) and over DDS (one tacc_agent process per UAV, experience and
// weights topics, episodes one after another). Prints figures only.
//   tacc_bench_training [--scenario FILE] [--episodes E] [--no-dds]
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>
#include <vector>

#include "agent/common/cli_flags.hpp"
#include "agent/scenario/scenario.hpp"
#include "trainer/dds/dds_actors.hpp"
#include "trainer/env/inprocess.hpp"
#include "trainer/rl/mocpo.hpp"

int main(int argc, char** argv) {
  using namespace tacc;
  using Clock = std::chrono::steady_clock;
  auto flags = Flags::parse(argc, argv, {"scenario", "episodes"}, {"no-dds"});
  if (!flags) {
    std::fprintf(stderr, "%s\n", flags.error().message.c_str());
    return 2;
  }
  const std::string path = flags->get_or(
      "scenario", std::string(TACC_SOURCE_DIR) + "/launch/scenarios/swarm_30uav.json");
  auto episodes = flags->get_int("episodes", 8, 1, 100000);
  if (!episodes) {
    std::fprintf(stderr, "%s\n", episodes.error().message.c_str());
    return 2;
  }
  auto file = agent::load_scenario_file(path);
  if (!file) {
    std::fprintf(stderr, "%s\n", file.error().message.c_str());
    return 2;
  }
  // The trainer's default actor (the shape of the shipped policies), near P(transmit) = 0.5.
  const agent::MlpShape shape = trainer::MocpoOptions{}.actor;
  const auto policy = agent::GatePolicy::initial(shape, 1);
  std::printf("scenario %s, %d episodes, policy %dx%d (P(transmit) about 0.5)\n",
              file->name().c_str(), static_cast<int>(*episodes), shape.layers, shape.hidden);

  for (int threads : {1, 2}) {
    std::vector<size_t> counts(*episodes, 0);
    const auto t0 = Clock::now();
    trainer::parallel_for(static_cast<int>(*episodes), threads, [&](int e) {
      counts[e] =
          trainer::run_episode(*file, trainer::training_episode_seed(1, 0, e), policy, false, e)
              .decisions.size();
    });
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    size_t total = 0;
    for (size_t c : counts) total += c;
    std::printf(
        "in-process, %d thread%s: %8.0f decisions/s  (%zu decisions, %.2f s, %.3f s/episode)\n",
        threads, threads > 1 ? "s" : " ", total / wall, total, wall, wall / *episodes);
  }
  if (flags->has("no-dds")) return 0;

  trainer::DdsActorOptions o;
  o.scenario_path = path;
  o.log_dir = std::filesystem::temp_directory_path() /
              ("tacc_bench_training_" + std::to_string(::getpid()));
  const auto s0 = Clock::now();
  auto actors = trainer::DdsActorLearner::start(*file, 1, o);
  if (!actors) {
    std::fprintf(stderr, "DDS: %s\n", actors.error().message.c_str());
    return 1;
  }
  const double startup = std::chrono::duration<double>(Clock::now() - s0).count();
  if (auto st = (*actors)->publish_policy(policy, 1); !st) {
    std::fprintf(stderr, "DDS: %s\n", st.message().c_str());
    return 1;
  }
  const auto t0 = Clock::now();
  size_t total = 0;
  for (int e = 0; e < *episodes; ++e) {
    auto ep = (*actors)->run_episode(trainer::training_episode_seed(1, 0, e), e,
                                     trainer::RewardKind::kConflicts);
    if (!ep) {
      std::fprintf(stderr, "DDS: %s\n", ep.error().message.c_str());
      return 1;
    }
    total += ep->decisions.size();
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const auto& c = (*actors)->counters();
  std::printf(
      "over DDS, %d agent processes: %8.0f decisions/s  (%zu decisions, %.2f s, %.3f s/episode; "
      "start-up %.2f s; gaps %lld, missing %lld, invalid %lld)\n",
      (*actors)->num_agents(), total / wall, total, wall, wall / *episodes, startup,
      static_cast<long long>(c.gaps), static_cast<long long>(c.missing),
      static_cast<long long>(c.invalid));
  actors->reset();
  std::filesystem::remove_all(o.log_dir);
  return 0;
}
