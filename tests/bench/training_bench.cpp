// Training throughput: agent decisions per second collected for the trainer, in-process (the
// episodes on 1 and on 2 threads) and over DDS (one tacc_agent process per UAV, experience and
// weights topics, episodes one after another). Prints figures only.
//   tacc_bench_training [--scenario FILE] [--episodes E] [--no-dds] [--swarms K [--pairs P]]
// --swarms K: then P pairs (default 3) of one iteration of E episodes on one swarm and on K
// swarms in parallel (tacc_trainer --swarms K's RemoteEpisodes), alternating, each with the load
// average; the same seeds in both, so the same decisions.
#include <algorithm>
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
#include "trainer/training/episode_source.hpp"

int main(int argc, char** argv) {
  using namespace tacc;
  using Clock = std::chrono::steady_clock;
  auto flags = Flags::parse(argc, argv, {"scenario", "episodes", "swarms", "pairs"}, {"no-dds"});
  if (!flags) {
    std::fprintf(stderr, "%s\n", flags.error().message.c_str());
    return 2;
  }
  const std::string path = flags->get_or(
      "scenario", std::string(TACC_SOURCE_DIR) + "/launch/scenarios/swarm_30uav.json");
  auto episodes = flags->get_int("episodes", 8, 1, 100000);
  auto swarms = flags->get_int("swarms", 1, 1, 64);
  auto pairs = flags->get_int("pairs", 3, 1, 1000);
  if (auto e = first_error(episodes, swarms, pairs)) {
    std::fprintf(stderr, "%s\n", e->c_str());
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
  std::vector<std::filesystem::path> log_dirs{o.log_dir};
  if (*swarms > 1) {
    // One swarm and K swarms, started once each; pair p runs iteration p on both.
    using Source = trainer::RemoteEpisodes<trainer::DdsActorLearner>;
    std::vector<std::unique_ptr<Source>> sources;
    for (int k : {1, static_cast<int>(*swarms)}) {
      std::vector<std::unique_ptr<trainer::DdsActorLearner>> learners;
      for (int s = 0; s < k; ++s) {
        o.log_dir = std::filesystem::temp_directory_path() /
                    ("tacc_bench_training_" + std::to_string(::getpid()) + "_" +
                     std::to_string(sources.size()) + "_" + std::to_string(s));
        log_dirs.push_back(o.log_dir);
        auto learner = trainer::DdsActorLearner::start(*file, 1, o);
        if (!learner) {
          std::fprintf(stderr, "DDS: %s\n", learner.error().message.c_str());
          return 1;
        }
        learners.push_back(std::move(*learner));
      }
      sources.push_back(std::make_unique<Source>(std::move(learners), 1,
                                                 trainer::RewardKind::kConflicts, nullptr));
    }
    std::vector<double> ratios;
    for (int p = 0; p < *pairs; ++p) {
      double rate[2] = {0, 0};
      for (int i = 0; i < 2; ++i) {
        double load = 0;
        if (FILE* f = std::fopen("/proc/loadavg", "r")) {
          if (std::fscanf(f, "%lf", &load) != 1) load = 0;
          std::fclose(f);
        }
        std::vector<trainer::EpisodeOutcome> eps(*episodes);
        const auto t = Clock::now();
        if (auto st = sources[i]->run_iteration(policy, p, eps); !st) {
          std::fprintf(stderr, "DDS: %s\n", st.message().c_str());
          return 1;
        }
        const double s = std::chrono::duration<double>(Clock::now() - t).count();
        size_t n = 0;
        for (const auto& e : eps) n += e.decisions.size();
        rate[i] = n / s;
        std::printf("pair %d, %d swarm%s: %8.0f decisions/s  (%zu decisions, %.2f s, load %.2f)%s\n",
                    p + 1, sources[i]->swarms(), i ? "s" : " ", rate[i], n, s, load,
                    sources[i]->progress_note().c_str());
      }
      ratios.push_back(rate[1] / rate[0]);
    }
    std::sort(ratios.begin(), ratios.end());
    const size_t m = ratios.size() / 2;
    const double median = ratios.size() % 2 ? ratios[m] : (ratios[m - 1] + ratios[m]) / 2;
    std::printf("%lld swarms / 1 swarm: median %.2f (%.2f-%.2f) over %zu pairs\n",
                static_cast<long long>(*swarms), median, ratios.front(), ratios.back(),
                ratios.size());
  }
  for (const auto& dir : log_dirs) std::filesystem::remove_all(dir);  // the agents are gone
  return 0;
}
