#include "trainer/training/training_flags.hpp"

#include "agent/common/cli_flags.hpp"

namespace tacc::trainer {

const char* const kTrainerUsage =
    "usage: tacc_trainer --scenario FILE --out DIR [--mode inprocess|dds] [--iterations N] "
    "[--seed S]\n"
    "         [--aggregation splice|pad|discard] [--resume] [--episodes-per-iteration E] "
    "[--threads T]\n"
    "         [--cost-limit-bytes B] [--unconstrained] [--checkpoint-every K]\n"
    "         [--reward eq3|conflicts] [--profile XML] [--domain D] [--dds-timeout-s S]\n";

Result<TrainerCommand> parse_trainer_flags(int argc, char** argv) {
  auto flags = Flags::parse(
      argc, argv,
      {"scenario", "out", "mode", "iterations", "seed", "aggregation", "episodes-per-iteration",
       "threads", "cost-limit-bytes", "checkpoint-every", "reward", "profile", "domain",
       "dds-timeout-s", "algorithm", "select-every", "select-seeds"},
      {"resume", "unconstrained", "quiet"});
  if (!flags) return flags.error();
  if (flags->version_requested()) {
    TrainerCommand c;
    c.version = true;
    return c;
  }
  if (!flags->has("scenario") || !flags->has("out"))
    return Error::invalid_argument("--scenario and --out are required");
  const std::string mode = flags->get_or("mode", "inprocess");
  if (mode != "inprocess" && mode != "dds")
    return Error::invalid_argument("--mode: must be inprocess or dds, got '" + mode + "'");
  auto iterations = flags->get_int("iterations", 100, 1, 1'000'000);
  auto seed = flags->get_uint64("seed", 1);
  auto episodes = flags->get_int("episodes-per-iteration", 4, 1, 64);  // seeds: 64 per iteration
  auto threads = flags->get_int("threads", 2, 1, 256);
  auto every = flags->get_int("checkpoint-every", 10, 1, 1'000'000);
  auto limit_bytes = flags->get_double("cost-limit-bytes", -1, -1, 1e9);
  auto domain = flags->get_int("domain", -1, -1, 232);
  auto dds_timeout = flags->get_double("dds-timeout-s", 60, 1, 3600);
  auto select_every = flags->get_int("select-every", 0, 0, 1'000'000);
  auto select_seeds = flags->get_seed_range("select-seeds", "900001-900010", 1000);
  if (!select_every) return select_every.error();
  if (!select_seeds) return select_seeds.error();
  if (auto e =
          first_error(iterations, seed, episodes, threads, every, limit_bytes, domain, dds_timeout))
    return Error::invalid_argument(*e);
  TrainerCommand c;
  c.dds = mode == "dds";
  if (!c.dds && (flags->has("profile") || flags->has("domain") || flags->has("dds-timeout-s")))
    return Error::invalid_argument("--profile, --domain and --dds-timeout-s are for --mode dds");
  TrainingOptions& t = c.training;
  const std::string reward = flags->get_or("reward", "eq3");
  auto reward_kind = parse_reward(reward);
  if (!reward_kind) return reward_kind.error().with_context("--reward");
  t.reward = *reward_kind;
  auto aggregation = parse_aggregation(flags->get_or("aggregation", "splice"));
  if (!aggregation) return aggregation.error().with_context("--aggregation");
  t.aggregation = *aggregation;
  auto algorithm = parse_algorithm(flags->get_or("algorithm", "mocpo"));
  if (!algorithm) return algorithm.error().with_context("--algorithm");
  t.algorithm = *algorithm;
  t.scenario_path = *flags->get("scenario");
  t.out_dir = *flags->get("out");
  t.iterations = static_cast<int>(*iterations);
  t.seed = *seed;
  t.episodes_per_iteration = static_cast<int>(*episodes);
  t.threads = static_cast<int>(*threads);
  t.checkpoint_every = static_cast<int>(*every);
  t.cost_limit_bytes = *limit_bytes;
  t.constrained = !flags->has("unconstrained");
  t.resume = flags->has("resume");
  t.select_every = static_cast<int>(*select_every);
  std::tie(t.select_first_seed, t.select_last_seed) = *select_seeds;
  c.profile = flags->get_or("profile", "");
  c.domain = static_cast<int>(*domain);
  c.dds_timeout_s = *dds_timeout;
  c.quiet = flags->has("quiet");
  return c;
}

}  // namespace tacc::trainer
