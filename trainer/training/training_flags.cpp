#include "trainer/training/training_flags.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "agent/common/cli_flags.hpp"
#include "trainer/training/restarts.hpp"

namespace tacc::trainer {

namespace {

std::string g(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

}  // namespace

std::vector<FlagSpec> learning_flags() {
  const MocpoOptions d;
  return {
      flag_value("actor-hidden", "N", "the gate's units per hidden layer, 1 to 4096",
                 std::to_string(d.actor.hidden)),
      flag_value("actor-layers", "L", "the gate's hidden layers, 1 to 8",
                 std::to_string(d.actor.layers)),
      flag_value("critic-hidden", "N",
                 "units per hidden layer of the critic and the penalty network, 1 to 4096",
                 std::to_string(d.critic.hidden)),
      flag_value("critic-layers", "L", "hidden layers of the critic and the penalty network, 1 to 8",
                 std::to_string(d.critic.layers)),
      flag_value("actor-lr", "R", "the gate's Adam learning rate, (0, 1]", g(d.actor_adam.learning_rate)),
      flag_value("critic-lr", "R", "the critic's and penalty network's Adam learning rate, (0, 1]",
                 g(d.critic_adam.learning_rate)),
      flag_value("clip", "E", "PPO's clip range epsilon, (0, 1]", g(d.clip)),
      flag_value("entropy", "C", "the entropy bonus coefficient, 0 to 10", g(d.entropy_coef)),
      flag_value("gae-lambda", "L", "GAE's lambda, 0 to 1", g(d.gae_lambda)),
      flag_value("gamma", "G", "the discount per decision, 0 to 1", g(d.gamma)),
      flag_value("epochs", "K", "passes over each iteration's samples, 1 to 1000",
                 std::to_string(d.epochs)),
      flag_value("minibatch", "M", "samples per gradient step, 1 to 16777216",
                 std::to_string(d.minibatch)),
      flag_value("episode-weights", "decisions|episodes",
                 "how the gate's loss weighs an iteration's samples: every decision alike, or "
                 "every episode alike (advantages standardised within each episode; for scenario "
                 "families, where the large swarms' decisions would fill the batch) (default: "
                 "episodes with --family, else decisions)")};
}

Status parse_learning_flags(const Flags& flags, MocpoOptions& o) {
  auto actor_hidden = flags.get_int("actor-hidden", o.actor.hidden, 1, 4096);
  auto actor_layers = flags.get_int("actor-layers", o.actor.layers, 1, 8);
  auto critic_hidden = flags.get_int("critic-hidden", o.critic.hidden, 1, 4096);
  auto critic_layers = flags.get_int("critic-layers", o.critic.layers, 1, 8);
  auto actor_lr = flags.get_double("actor-lr", o.actor_adam.learning_rate, 0, 1);
  auto critic_lr = flags.get_double("critic-lr", o.critic_adam.learning_rate, 0, 1);
  auto clip = flags.get_double("clip", o.clip, 0, 1);
  auto entropy = flags.get_double("entropy", o.entropy_coef, 0, 10);
  auto gae_lambda = flags.get_double("gae-lambda", o.gae_lambda, 0, 1);
  auto gamma = flags.get_double("gamma", o.gamma, 0, 1);
  auto epochs = flags.get_int("epochs", o.epochs, 1, 1000);
  auto minibatch = flags.get_int("minibatch", o.minibatch, 1, 1 << 24);
  auto weights = parse_episode_weights(flags.get_or("episode-weights", to_string(o.episode_weights)));
  if (!weights) return weights.error().with_context("--episode-weights");
  if (auto e = first_error(actor_hidden, actor_layers, critic_hidden, critic_layers, actor_lr,
                           critic_lr, clip, entropy, gae_lambda, gamma, epochs, minibatch))
    return Error::invalid_argument(*e);
  for (const auto& [name, value] :
       {std::pair{"actor-lr", *actor_lr}, {"critic-lr", *critic_lr}, {"clip", *clip}})
    if (value <= 0)
      return Error::invalid_argument(std::string("--") + name + ": must be > 0, got " + g(value));
  o.actor.hidden = static_cast<int>(*actor_hidden);
  o.actor.layers = static_cast<int>(*actor_layers);
  o.critic.hidden = static_cast<int>(*critic_hidden);
  o.critic.layers = static_cast<int>(*critic_layers);
  o.actor_adam.learning_rate = *actor_lr;
  o.critic_adam.learning_rate = *critic_lr;
  o.clip = *clip;
  o.entropy_coef = *entropy;
  o.gae_lambda = *gae_lambda;
  o.gamma = *gamma;
  o.epochs = static_cast<int>(*epochs);
  o.minibatch = static_cast<int>(*minibatch);
  o.episode_weights = *weights;
  return {};
}

const ToolFlags& trainer_tool_flags() {
  static const ToolFlags tool = [] {
    ToolFlags t{
      "tacc_trainer",
      "Trains the communication gate with MOCPO (or a baseline) from spliced asynchronous\n"
      "experience; writes DIR/training.csv, DIR/policy.pb and DIR/checkpoint.pb.",
      {flag_value(
           "scenario", "FILE",
           "the scenario file (JSON); required unless --family or --resume (which takes the "
           "checkpoint's)"),
       flag_value("family", "FILE",
                  "a scenario family (JSON, idl/scenario_family.proto): every episode draws its "
                  "scenario from it by its seed, the selection seeds too; instead of --scenario, "
                  "in process only"),
       flag_required("out", "DIR", "the training directory"),
       flag_value("mode", "inprocess|dds",
                  "episodes in this process, or hosted by tacc_agent processes over DDS",
                  "inprocess"),
       flag_value("iterations", "N",
                  "the run's total iterations, 1 to 1000000; with --resume: train until iteration "
                  "N (default: the checkpoint's total)",
                  "100"),
       flag_value("seed", "S", "the training seed", "1"),
       flag_value("aggregation", "splice|pad|discard", "how asynchronous experience is aligned",
                  "splice"),
       flag_switch("resume",
                   "continue the run in DIR from its checkpoint: every setting that shapes the run "
                   "comes from it; a flag that contradicts it is refused"),
       flag_switch("force",
                   "a new run into a DIR that holds one: that run's files are removed first "
                   "(without it such a DIR is refused)"),
       flag_value("episodes-per-iteration", "E", "episodes per iteration, 1 to 64", "4"),
       flag_value("threads", "T", "inprocess: episode threads, 1 to 256", "2"),
       flag_value("restarts", "K",
                  "train K independent runs (restart r with seed K (S - 1) + r, in "
                  "DIR/restart_r/), all at once on the threads, and keep the one whose selected "
                  "policy the selection rule prefers, judged again on the selection seeds, as "
                  "DIR/best_policy.pb (DIR/restarts.csv compares them); 1 to 64, in process, "
                  "with checkpoint selection; --resume takes the count from DIR",
                  "1"),
       flag_value("combine", "best|ensemble",
                  "with --restarts: what DIR/best_policy.pb is, the best restart's selected "
                  "policy or the ensemble of every restart's (its P(transmit) the mean of theirs)",
                  "best"),
       flag_switch("news-fits",
                   "with --restarts: DIR/best_policy.pb gets the news-fits rule (news the last "
                   "frame had free slots for is sent without asking the network); training and "
                   "selection run without it"),
       flag_switch("train-with-news-fits",
                   "the gate has the news-fits rule from the first iteration: in the training "
                   "and selection episodes and in every policy the run writes (a run of restarts "
                   "delivers it too); the network learns only the decisions the rule leaves it; "
                   "in process"),
       flag_value("cost-limit-bytes", "B",
                  "the cost limit c_sup in bytes per decision; -1: derived from the scenario "
                  "(eq. 5-6)",
                  "-1"),
       flag_switch("unconstrained", "no cost constraint (the Lagrangian term off)"),
       flag_value("cost-before-tstar", "W",
                  "the weight in the cost of the bytes an episode sends before its t* (every "
                  "byte of an unconverged one), 0 to 1: 1 charges every byte alike; 0 only what "
                  "is sent once the allocation has settled (the cost, training.csv's "
                  "mean_cost_kb, is the weighted one; c_sup is not scaled)",
                  "1"),
       flag_value("checkpoint-every", "K", "checkpoint every K iterations", "10"),
       flag_value("reward", "conflicts|conflict-share|conflict-time|eq3",
                  "conflicts: minus the conflicts every frame; conflict-share: minus the "
                  "conflict ratio (eq. 19) every frame, alike for every swarm size (for "
                  "--family); conflict-time: conflict-share minus 1 in every frame with a "
                  "conflict (about -t*: values convergence time); eq3: the shared reward of eq. 3 (its episode sum telescopes to 0)",
                  "conflicts"),
       flag_value("algorithm", "mocpo|a2po|hatrpo|macpo", "the learning algorithm", "mocpo"),
       flag_value("select-every", "K",
                  "every K iterations run the greedy policy on the selection seeds and keep the "
                  "best in DIR/best_policy.pb; 0: never (default: 5 with --family, else 0)"),
       flag_value("select-seeds", "A-B",
                  "the selection seeds (at most 1000) (default: 900001-900030 with --family, "
                  "else 900001-900010)"),
       flag_value("select-rule", "reward|event-tstar",
                  "reward: the highest reward within the cost limit; event-tstar: the fewest "
                  "bytes among the candidates no slower than the event gate on any selection "
                  "seed (--select-tolerance; else the one least beyond) (default: event-tstar "
                  "with --family, else reward)"),
       flag_value("select-tolerance", "F,N[,E]",
                  "event-tstar: a candidate is no slower than the event gate when its t* is at "
                  "most F x the event gate's + N frames on every selection seed, or beyond that "
                  "by at most E on average (each seed's t* past the bound over the event gate's)",
                  "1,1,0"),
       flag_value("select-thresholds", "T1,T2",
                  "greedy thresholds in (0, 1) tried on every selection candidate: the greedy "
                  "gate transmits iff P(transmit) > T; the best is saved with its output bias "
                  "moved so that greedy is that rule",
                  "0.5"),
       flag_switch("select-keep-candidates",
                   "save every selection candidate (each round and threshold) as "
                   "DIR/candidates/iteration_K_threshold_T.pb"),
       flag_value("select-average", "D",
                  "the selection's candidates are the exponential moving average of the gate's "
                  "weights over the iterations (decay D per iteration, 0 to 0.999) instead of "
                  "the iterates; 0: the iterates",
                  "0"),
       flag_value("drop-features", "A,B",
                  "feature names the trained gate must not read: their first-layer weights stay "
                  "zero (names of the latest feature set, as in the policy's observation_spec)"),
       flag_value("profile", "XML", "--mode dds: DDS participant profile file (default: loopback)"),
       flag_value("domain", "D", "--mode dds: DDS domain, 0 to 232; -1: a free one", "-1"),
       flag_value("swarms", "K",
                  "--mode dds: K swarms in parallel, each its channel and agent processes on a DDS "
                  "domain of its own (with --domain D: D to D+K-1); episode e of an iteration "
                  "runs on swarm e mod K; 1 to 64 and at most --episodes-per-iteration",
                  "1"),
       flag_value("dds-timeout-s", "S", "--mode dds: how long to wait for the agents, 1 to 3600",
                  "60"),
       flag_value("hosts", "FILE",
                  "--mode dds: the agents on other hosts, as tacc_launch --hosts FILE places "
                  "them (every swarm alike, or by a host's \"swarms\"); the channel host is "
                  "this machine"),
       flag_value("security", "on|off",
                  "--mode dds: DDS Security (a CA, certificates and permissions made for the run; "
                  "default: on with --hosts, else off)"),
       flag_switch("quiet", "no progress lines")},
      "Exit codes: 0 done, 2 bad input, 1 failure, 130 interrupted (after checkpointing)."};
    for (FlagSpec& f : learning_flags()) t.flags.push_back(std::move(f));
    return t;
  }();
  return tool;
}

Status check_swarms_for_episodes(int swarms, int episodes) {
  if (swarms <= episodes) return {};
  return Error::invalid_argument("--swarms: " + std::to_string(swarms) + " swarms for " +
                                 std::to_string(episodes) +
                                 " episodes per iteration would leave swarms idle");
}

Result<TrainerCommand> parse_trainer_flags(int argc, char** argv) {
  auto flags = Flags::parse(argc, argv, trainer_tool_flags());
  if (!flags) return flags.error();
  if (flags->version_requested() || flags->help_requested()) {
    TrainerCommand c;
    c.version = flags->version_requested();
    c.help = flags->help_requested();
    return c;
  }
  if (flags->has("scenario") && flags->has("family"))
    return Error::invalid_argument("--scenario and --family exclude each other");
  if (!flags->has("out") ||
      (!flags->has("scenario") && !flags->has("family") && !flags->has("resume")))
    return Error::invalid_argument("--scenario and --out are required");
  const bool family = flags->has("family");
  if (flags->has("resume") && flags->has("force"))
    return Error::invalid_argument("--resume and --force exclude each other");
  const std::string mode = flags->get_or("mode", "inprocess");
  if (mode != "inprocess" && mode != "dds")
    return Error::invalid_argument("--mode: must be inprocess or dds, got '" + mode + "'");
  auto iterations = flags->get_int("iterations", 100, 1, 1'000'000);
  auto seed = flags->get_uint64("seed", 1);
  auto episodes = flags->get_int("episodes-per-iteration", 4, 1, 64);  // seeds: 64 per iteration
  auto threads = flags->get_int("threads", 2, 1, 256);
  auto every = flags->get_int("checkpoint-every", 10, 1, 1'000'000);
  auto limit_bytes = flags->get_double("cost-limit-bytes", -1, -1, 1e9);
  auto cost_before = flags->get_double("cost-before-tstar", 1, 0, 1);
  auto domain = flags->get_int("domain", -1, -1, 232);
  auto dds_timeout = flags->get_double("dds-timeout-s", 60, 1, 3600);
  auto swarms = flags->get_int("swarms", 1, 1, kMaxSwarms);
  auto restarts = flags->get_int("restarts", 1, 1, kMaxRestarts);
  // Checkpoint selection on held-out draws is the default of a family run: every 5 iterations, on
  // 30 draws (README, the third training of the general gate: with 10 draws and every 10 the
  // draws missed swarms where the kept gate was slower than the event gate).
  auto select_every = flags->get_int("select-every", family ? 5 : 0, 0, 1'000'000);
  auto select_seeds = flags->get_seed_range(
      "select-seeds", family ? "900001-900030" : "900001-900010", 1000);
  if (!select_every) return select_every.error();
  if (!select_seeds) return select_seeds.error();
  if (auto e =
          first_error(iterations, seed, episodes, threads, every, limit_bytes, cost_before, domain,
                      dds_timeout))
    return Error::invalid_argument(*e);
  if (!swarms) return Error::invalid_argument(swarms.error().message);
  if (!restarts) return Error::invalid_argument(restarts.error().message);
  TrainerCommand c;
  c.dds = mode == "dds";
  c.restarts = static_cast<int>(*restarts);
  c.restarts_given = flags->has("restarts");
  if (c.dds && c.restarts > 1)
    return Error::invalid_argument("--restarts is for --mode inprocess (--swarms runs one run's "
                                   "episodes on several DDS swarms)");
  if (c.dds && flags->has("train-with-news-fits"))
    return Error::invalid_argument("--train-with-news-fits is for --mode inprocess (the agents' "
                                   "experience over DDS does not say which sends the rule made)");
  if (c.restarts == 1 && !flags->has("resume") && (flags->has("combine") || flags->has("news-fits")))
    return Error::invalid_argument(
        "--combine and --news-fits say what a run of restarts delivers: give --restarts K (K >= 2)");
  if (c.restarts > 1 && *select_every == 0 && !flags->has("resume"))
    return Error::invalid_argument(
        "--restarts keeps the restart whose selected policy is best: it needs checkpoint "
        "selection (--select-every K > 0, the default with --family)");
  if (c.dds && family)
    return Error::invalid_argument(
        "--family is for --mode inprocess (the agent processes of --mode dds are one swarm)");
  if (!c.dds && (flags->has("profile") || flags->has("domain") || flags->has("dds-timeout-s")))
    return Error::invalid_argument("--profile, --domain and --dds-timeout-s are for --mode dds");
  if (!c.dds && flags->has("security"))
    return Error::invalid_argument("--security is for --mode dds");
  if (!c.dds && flags->has("swarms"))
    return Error::invalid_argument("--swarms is for --mode dds (in process, --threads runs "
                                   "episodes in parallel)");
  // A swarm beyond the iteration's episodes would get none: checked with the machine's capacity
  // once the run's settings are known, before its files are touched (tacc_trainer_main.cpp).
  // Each swarm holds a domain of its own.
  if (*domain >= 0 && *domain + *swarms - 1 > 232)
    return Error::invalid_argument("--swarms: " + std::to_string(*swarms) +
                                   " swarms from --domain " + std::to_string(*domain) +
                                   " need domains up to " + std::to_string(*domain + *swarms - 1) +
                                   ", above 232");
  c.swarms = static_cast<int>(*swarms);
  if (!c.dds && flags->has("hosts")) return Error::invalid_argument("--hosts is for --mode dds");
  if (flags->has("hosts") && flags->has("profile"))
    return Error::invalid_argument(
        "--hosts: not with --profile (the hosts file gives every process its addresses)");
  c.hosts = flags->get_or("hosts", "");
  const std::string security = flags->get_or("security", c.hosts.empty() ? "off" : "on");
  if (security != "on" && security != "off")
    return Error::invalid_argument("--security: must be on or off, got '" + security + "'");
  c.security = security == "on";
  TrainingOptions& t = c.training;
  const std::string reward = flags->get_or("reward", "conflicts");
  auto reward_kind = parse_reward(reward);
  if (!reward_kind) return reward_kind.error().with_context("--reward");
  t.reward = *reward_kind;
  auto aggregation = parse_aggregation(flags->get_or("aggregation", "splice"));
  if (!aggregation) return aggregation.error().with_context("--aggregation");
  t.aggregation = *aggregation;
  auto algorithm = parse_algorithm(flags->get_or("algorithm", "mocpo"));
  if (!algorithm) return algorithm.error().with_context("--algorithm");
  t.algorithm = *algorithm;
  // with --resume: the checkpoint's
  t.scenario_path = family ? *flags->get("family") : flags->get_or("scenario", "");
  t.family = family;
  t.out_dir = *flags->get("out");
  t.iterations = static_cast<int>(*iterations);
  t.seed = *seed;
  t.episodes_per_iteration = static_cast<int>(*episodes);
  t.threads = static_cast<int>(*threads);
  t.checkpoint_every = static_cast<int>(*every);
  t.cost_limit_bytes = *limit_bytes;
  t.constrained = !flags->has("unconstrained");
  t.cost_before_tstar = *cost_before;
  if (!t.constrained && flags->has("cost-before-tstar"))
    return Error::invalid_argument(
        "--cost-before-tstar weighs the cost of the constraint, which --unconstrained turns off");
  t.resume = flags->has("resume");
  t.force = flags->has("force");
  for (const char* name :
       {"scenario", "family", "iterations", "seed", "aggregation", "episodes-per-iteration",
        "cost-limit-bytes", "reward", "algorithm", "select-every", "select-seeds", "unconstrained",
        "cost-before-tstar", "select-rule", "select-tolerance", "select-thresholds",
        "select-average", "drop-features", "combine", "news-fits", "train-with-news-fits"})
    if (flags->has(name)) t.given_flags.insert(name);
  // A family's swarms differ in size, and under MOCPO every episode counts alike by default
  // (mocpo.hpp's EpisodeWeights); a single scenario's episodes are alike anyway, and the baselines'
  // per-agent trust-region steps are normalised, so that the weights mostly cancel there.
  if (family && t.algorithm == Algorithm::kMocpo) t.learner.episode_weights = EpisodeWeights::kEpisodes;
  if (auto st = parse_learning_flags(*flags, t.learner); !st) return st.error();
  for (const char* name : kLearningFlags)
    if (flags->has(name)) t.given_flags.insert(name);
  t.select_every = static_cast<int>(*select_every);
  std::tie(t.select_first_seed, t.select_last_seed) = *select_seeds;
  auto select_rule = parse_select_rule(flags->get_or("select-rule", family ? "event-tstar" : "reward"));
  if (!select_rule) return select_rule.error().with_context("--select-rule");
  t.select_rule = *select_rule;
  auto tolerance = parse_select_tolerance(flags->get_or("select-tolerance", "1,1,0"));
  if (!tolerance) return tolerance.error().with_context("--select-tolerance");
  t.select_tolerance = *tolerance;
  // A resume without --select-rule takes the checkpoint's rule: resumed_options checks it there.
  if (flags->has("select-tolerance") && t.select_rule != SelectRule::kEventTstar &&
      !(t.resume && !flags->has("select-rule")))
    return Error::invalid_argument("--select-tolerance is event-tstar's bound; --select-rule is "
                                   "reward");
  t.select_keep_candidates = flags->has("select-keep-candidates");
  const std::string combine = flags->get_or("combine", "best");
  if (combine != "best" && combine != "ensemble")
    return Error::invalid_argument("--combine: must be best or ensemble, got '" + combine + "'");
  t.ensemble = combine == "ensemble";
  t.news_fits = flags->has("news-fits");
  t.train_news_fits = flags->has("train-with-news-fits");
  auto select_average = flags->get_double("select-average", 0, 0, kMaxSelectAverage);
  if (!select_average) return select_average.error();
  t.select_average = *select_average;
  // A resume's selection rounds are the checkpoint's: resumed_options reads them there.
  if (t.select_average > 0 && t.select_every == 0 && !t.resume)
    return Error::invalid_argument("--select-average averages the selection's candidates: the run "
                                   "has no selection rounds (--select-every 0)");
  for (const std::string& item : split_list(flags->get_or("select-thresholds", "0.5"))) {
    char* end = nullptr;
    const double value = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !(value > 0 && value < 1))
      return Error::invalid_argument("--select-thresholds: each must be a number in (0, 1), got '" +
                                     item + "'");
    if (std::find(t.select_thresholds.begin(), t.select_thresholds.end(), value) !=
        t.select_thresholds.end())
      return Error::invalid_argument("--select-thresholds: '" + item + "' is given twice");
    t.select_thresholds.push_back(value);
  }
  if (t.select_thresholds.size() > kMaxSelectThresholds)
    return Error::invalid_argument("--select-thresholds: at most " +
                                   std::to_string(kMaxSelectThresholds) + " thresholds, got " +
                                   std::to_string(t.select_thresholds.size()));
  t.dropped_features = split_list(flags->get_or("drop-features", ""));
  c.profile = flags->get_or("profile", "");
  c.domain = static_cast<int>(*domain);
  c.dds_timeout_s = *dds_timeout;
  c.quiet = flags->has("quiet");
  return c;
}

}  // namespace tacc::trainer
