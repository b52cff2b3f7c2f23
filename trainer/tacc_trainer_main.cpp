// tacc_trainer: trains the communication gate with MOCPO from spliced asynchronous experience.
//   tacc_trainer --scenario FILE --out DIR [--mode inprocess|dds] [--iterations N] [--seed S]
//                [--aggregation splice|pad|discard] [--resume] [--episodes-per-iteration E]
//                [--threads T] [--cost-limit-bytes B] [--unconstrained] [--checkpoint-every K]
//                [--reward eq3|conflicts] [--profile XML] [--domain D] [--dds-timeout-s S]
//                [--algorithm mocpo|a2po|hatrpo|macpo] [--select-every K] [--select-seeds A-B]
// --select-every K: every K iterations the policy is run greedily on the selection seeds (default
// 900001-900010: neither training nor evaluation seeds) and DIR/best_policy.pb keeps the best so
// far: among the policies within the cost limit the one with the highest episode reward, else
// the cheapest (DIR/selection.csv has every candidate). The final iterate is not always the best.
// inprocess: the episodes run in this process on T threads. dds: the actor-learner deployment
// (trainer/dds/dds_actors.hpp): one tacc_agent process per UAV, experience and policy weights over
// DDS, episodes one after another; the same seeds give the same experience as inprocess.
// Writes DIR/training.csv (one row per iteration), DIR/policy.pb and DIR/checkpoint.pb (every K
// iterations, at the end and on Ctrl-C), and in dds mode DIR/logs/agent_N.log. Exit codes:
// 0 done, 2 bad input, 1 failure, 130 interrupted (after checkpointing).
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "agent/common/cli_flags.hpp"
#include "agent/scenario/scenario.hpp"
#include "trainer/dds/dds_actors.hpp"
#include "trainer/env/inprocess.hpp"
#include "trainer/rl/mocpo.hpp"

namespace {

namespace fs = std::filesystem;
using namespace tacc;
std::atomic<bool> g_stop{false};
std::string g_command = "tacc_trainer";  // the command line, recorded in the policy it writes
void on_signal(int) { g_stop = true; }

int usage_error(const std::string& what) {
  std::cerr
      << "tacc_trainer: " << what
      << "\nusage: tacc_trainer --scenario FILE --out DIR [--mode inprocess|dds] "
         "[--iterations N] [--seed S]\n"
         "         [--aggregation splice|pad|discard] [--resume] [--episodes-per-iteration "
         "E] [--threads T]\n"
         "         [--cost-limit-bytes B] [--unconstrained] [--checkpoint-every K]\n"
         "         [--reward eq3|conflicts] [--profile XML] [--domain D] [--dds-timeout-s S]\n";
  return 2;
}

idl::NetworkWeights weights_of(const agent::Mlp& m) {
  idl::NetworkWeights w;
  w.set_inputs(m.shape().inputs);
  w.set_hidden(m.shape().hidden);
  w.set_layers(m.shape().layers);
  for (int i = 0; i < m.parameters().size(); ++i) w.add_parameters(m.parameters()(i));
  return w;
}

Status load_weights(const idl::NetworkWeights& w, agent::Mlp& m) {
  if (static_cast<int>(w.inputs()) != m.shape().inputs ||
      static_cast<int>(w.hidden()) != m.shape().hidden ||
      static_cast<int>(w.layers()) != m.shape().layers)
    return Error::corruption("network shape differs from this trainer's");
  return m.set_parameters(
      Eigen::Map<const Eigen::VectorXd>(w.parameters().data(), w.parameters_size()));
}

Status save_checkpoint(const fs::path& dir, const trainer::Mocpo& m, int iteration, uint64_t seed,
                       trainer::Aggregation agg, double cost_limit, const std::string& reward) {
  idl::TrainerCheckpoint c;
  *c.mutable_policy() = m.policy().to_proto(iteration, g_command);
  *c.mutable_critic() = weights_of(m.critic());
  *c.mutable_penalty() = weights_of(m.penalty());
  c.set_lambda(m.lambda());
  c.set_lambda_integral(m.lambda_integral());
  c.set_iteration(iteration);
  c.set_seed(seed);
  c.set_aggregation(trainer::to_string(agg));
  c.set_cost_limit(cost_limit);
  c.set_algorithm(trainer::to_string(m.options().algorithm));
  c.set_reward(reward);
  c.set_checksum(agent::fnv1a_hex(c.SerializeAsString()));
  const fs::path tmp = dir / "checkpoint.pb.tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!c.SerializeToOstream(&out)) return Error::io_error(tmp.string() + ": cannot write");
  }
  fs::rename(tmp, dir / "checkpoint.pb");
  return m.policy().save((dir / "policy.pb").string(), iteration, g_command);
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) g_command += std::string(" ") + argv[i];
  auto flags = Flags::parse(
      argc, argv,
      {"scenario", "out", "mode", "iterations", "seed", "aggregation", "episodes-per-iteration",
       "threads", "cost-limit-bytes", "checkpoint-every", "reward", "profile", "domain",
       "dds-timeout-s", "algorithm", "select-every", "select-seeds"},
      {"resume", "unconstrained", "quiet"});
  if (!flags) return usage_error(flags.error().message);
  if (!flags->has("scenario") || !flags->has("out"))
    return usage_error("--scenario and --out are required");
  const std::string mode = flags->get_or("mode", "inprocess");
  if (mode != "inprocess" && mode != "dds")
    return usage_error("--mode: must be inprocess or dds, got '" + mode + "'");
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
  if (!select_every) return usage_error(select_every.error().message);
  if (!select_seeds) return usage_error(select_seeds.error().message);
  if (auto e =
          first_error(iterations, seed, episodes, threads, every, limit_bytes, domain, dds_timeout))
    return usage_error(*e);
  const bool dds = mode == "dds";
  if (!dds && (flags->has("profile") || flags->has("domain") || flags->has("dds-timeout-s")))
    return usage_error("--profile, --domain and --dds-timeout-s are for --mode dds");
  const std::string reward_name = flags->get_or("reward", "eq3");
  if (reward_name != "eq3" && reward_name != "conflicts")
    return usage_error("--reward: must be eq3 or conflicts, got '" + reward_name + "'");
  const auto reward_kind =
      reward_name == "eq3" ? trainer::RewardKind::kEq3 : trainer::RewardKind::kConflicts;
  trainer::Aggregation agg;
  if (!trainer::parse_aggregation(flags->get_or("aggregation", "splice"), &agg))
    return usage_error("--aggregation: must be splice, pad or discard, got '" +
                       *flags->get("aggregation") + "'");
  auto file = agent::load_scenario_file(*flags->get("scenario"));
  if (!file) {
    std::cerr << "tacc_trainer: " << file.error().message << "\n";
    return 2;
  }
  auto probe = agent::resolve_scenario(*file, *seed);
  if (!probe) {
    std::cerr << "tacc_trainer: invalid scenario:\n" << probe.error().message << "\n";
    return 2;
  }
  const fs::path out = *flags->get("out");
  fs::create_directories(out);

  trainer::MocpoOptions mo;
  if (!trainer::parse_algorithm(flags->get_or("algorithm", "mocpo"), &mo.algorithm))
    return usage_error("--algorithm: must be mocpo, a2po, hatrpo or macpo, got '" +
                       *flags->get("algorithm") + "'");
  mo.seed = *seed;
  mo.constrained = !flags->has("unconstrained");
  mo.cost_scale = 1000.0;  // costs in kB
  trainer::Mocpo m(mo);
  int start = 0;
  double cost_limit_kb = *limit_bytes >= 0 ? *limit_bytes / 1000.0 : -1.0;
  if (flags->has("resume")) {
    std::ifstream in(out / "checkpoint.pb", std::ios::binary);
    idl::TrainerCheckpoint c;
    if (!in || !c.ParseFromIstream(&in)) {
      std::cerr << "tacc_trainer: --resume: " << (out / "checkpoint.pb")
                << " missing or unreadable\n";
      return 2;
    }
    idl::TrainerCheckpoint unsummed = c;
    unsummed.clear_checksum();
    if (c.checksum() != agent::fnv1a_hex(unsummed.SerializeAsString())) {
      std::cerr << "tacc_trainer: --resume: " << (out / "checkpoint.pb")
                << ": checksum mismatch (corrupted)\n";
      return 2;
    }
    auto policy = agent::GatePolicy::from_proto(c.policy());
    if (!policy) {
      std::cerr << "tacc_trainer: --resume: " << policy.error().message << "\n";
      return 2;
    }
    if (auto st = load_weights(c.critic(), m.mutable_critic()); !st)
      return usage_error("--resume: critic: " + st.message());
    if (auto st = load_weights(c.penalty(), m.mutable_penalty()); !st)
      return usage_error("--resume: penalty: " + st.message());
    const std::string algo = c.algorithm().empty() ? "mocpo" : c.algorithm();
    if (algo != trainer::to_string(mo.algorithm))
      return usage_error("--resume: the checkpoint was trained with --algorithm " + algo);
    m.policy() = std::move(*policy);
    // Older checkpoints have no integral: lambda itself was the integral then.
    m.set_lambda_state(c.lambda(), c.has_lambda_integral() ? c.lambda_integral() : c.lambda());
    start = static_cast<int>(c.iteration());
    if (cost_limit_kb < 0) cost_limit_kb = c.cost_limit();
    std::fprintf(stderr, "tacc_trainer: resumed after iteration %d (lambda %.4f)\n", start,
                 m.lambda());
  }

  // c_sup (eq. 5-6), in kB per decision: p_sup * E[bytes of a message]. p_sup is the largest
  // transmission probability the TDMA frame carries: slots per frame over the slots the swarm
  // would ask for if every agent sent at every round (n agents, a round every ~c frames).
  if (cost_limit_kb < 0) {
    const auto warm = trainer::run_episode(*file, *seed + 999'999, m.policy(), false);
    double bytes = 0;
    int sent = 0;
    for (const auto& d : warm.decisions)
      if (d.action) bytes += d.cost, ++sent;
    const auto& s = *probe;
    const double mean_bytes = sent ? bytes / sent : 0.0;
    const double slots_per_msg = std::max(1.0, std::ceil(8 * mean_bytes / s.channel.mtu_bits));
    const double rounds_per_frame = 2.0 / (s.nodes.compute_frames_min + s.nodes.compute_frames_max);
    const double p_sup = std::clamp(
        s.channel.slots_per_frame / (s.num_agents() * rounds_per_frame * slots_per_msg), 0.0, 1.0);
    cost_limit_kb = p_sup * mean_bytes / 1000.0;
    std::fprintf(stderr,
                 "tacc_trainer: c_sup = p_sup * E[message] = %.3f * %.0f B = %.1f B per decision "
                 "(p_sup = %d slots / (%d agents * %.2f rounds/frame * %.0f slots/message))\n",
                 p_sup, mean_bytes, 1000 * cost_limit_kb, s.channel.slots_per_frame, s.num_agents(),
                 rounds_per_frame, slots_per_msg);
  } else {
    std::fprintf(stderr, "tacc_trainer: c_sup = %.1f B per decision (%s)\n", 1000 * cost_limit_kb,
                 *limit_bytes >= 0 ? "--cost-limit-bytes" : "from the checkpoint");
  }
  m.set_cost_limit(cost_limit_kb);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::unique_ptr<trainer::DdsActorLearner> actors;
  if (dds) {
    trainer::DdsActorOptions ao;
    ao.scenario_path = *flags->get("scenario");
    ao.log_dir = out / "logs";
    ao.profile = flags->get_or("profile", "");
    ao.domain = static_cast<int>(*domain);
    ao.timeout_s = *dds_timeout;
    auto started = trainer::DdsActorLearner::start(*file, *seed, ao, &g_stop);
    if (!started) {
      std::cerr << "tacc_trainer: --mode dds: " << started.error().message << "\n";
      return g_stop ? 130 : 1;
    }
    actors = std::move(*started);
    std::fprintf(stderr, "tacc_trainer: %d agent processes on DDS domain %d (logs in %s)\n",
                 actors->num_agents(), actors->domain(), (out / "logs").c_str());
  }
  const bool fresh = start == 0 || !fs::exists(out / "training.csv");
  std::ofstream csv(out / "training.csv", fresh ? std::ios::trunc : std::ios::app);
  if (fresh)
    csv << "iteration,episodes,samples,episode_reward,conflict_ratio,bytes_per_frame,convergence_"
           "frame,converged_share,"
           "lambda,mean_cost_kb,approx_kl,entropy,transmit_share,wall_s,decisions_per_s,"
           "experience_gaps,experience_missing,experience_invalid\n";
  // Checkpoint selection (--select-every): restarts with the run (not kept in checkpoints).
  std::ofstream selection;
  if (*select_every > 0) {
    selection.open(out / "selection.csv", std::ios::trunc);
    selection
        << "iteration,episode_reward,convergence_frame,bytes_per_decision,within_limit,best\n";
  }
  bool have_best = false, best_feasible = false;
  double best_reward = 0, best_cost_kb = 0;
  const auto t0 = std::chrono::steady_clock::now();
  int it = start;
  for (; it < start + *iterations && !g_stop; ++it) {
    const auto collect_start = std::chrono::steady_clock::now();
    std::vector<trainer::EpisodeOutcome> eps(*episodes);
    if (dds) {
      std::string failure;
      if (auto st = actors->publish_policy(m.policy(), static_cast<uint64_t>(it) + 1); !st)
        failure = st.message();
      for (int e = 0; e < *episodes && failure.empty() && !g_stop; ++e) {
        auto ep = actors->run_episode(trainer::training_episode_seed(*seed, it, e), e, reward_kind);
        if (!ep)
          failure = ep.error().message;
        else
          eps[e] = std::move(*ep);
      }
      if (g_stop) break;
      if (!failure.empty()) {
        std::cerr << "tacc_trainer: iteration " << it + 1 << ": " << failure << "\n";
        (void)save_checkpoint(out, m, it, *seed, agg, cost_limit_kb, reward_name);
        return 1;
      }
    } else {
      trainer::parallel_for(static_cast<int>(*episodes), static_cast<int>(*threads), [&](int e) {
        eps[e] = trainer::run_episode(*file, trainer::training_episode_seed(*seed, it, e),
                                      m.policy(), false, e, reward_kind);
      });
    }
    const double collect_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - collect_start).count();
    std::vector<trainer::Sample> samples;
    double reward = 0, ratio = 0, bytes = 0, conv = 0, converged = 0, sent = 0, decisions = 0;
    for (auto& ep : eps) {
      for (auto& d : ep.decisions) {
        d.value = m.value(d.observation);
        d.cost_value = m.cost_value(d.observation);
        sent += d.action;
        ++decisions;
      }
      auto part = m.prepare(trainer::aggregate(ep.decisions, ep.reward, probe->num_agents(), agg));
      samples.insert(samples.end(), part.begin(), part.end());
      reward += ep.mean_reward / eps.size();
      ratio += ep.conflict_ratio / eps.size();
      bytes += ep.bytes_per_frame / eps.size();
      conv += static_cast<double>(ep.convergence_frame) / eps.size();
      converged += ep.converged ? 1.0 / eps.size() : 0.0;
    }
    const trainer::UpdateStats st = m.update(std::move(samples));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const trainer::ExperienceCounters xc =
        actors ? actors->counters() : trainer::ExperienceCounters{};
    char row[640];
    std::snprintf(
        row, sizeof row,
        "%d,%lld,%d,%.6f,%.6f,%.2f,%.2f,%.3f,%.6f,%.6f,%.6f,%.6f,%.4f,%.2f,%.0f,%lld,%lld,%lld\n",
        it + 1, static_cast<long long>(*episodes), st.samples, reward, ratio, bytes, conv,
        converged, st.lambda, st.mean_cost, st.approx_kl, st.entropy,
        decisions ? sent / decisions : 0.0, wall, collect_s > 0 ? decisions / collect_s : 0.0,
        static_cast<long long>(xc.gaps), static_cast<long long>(xc.missing),
        static_cast<long long>(xc.invalid));
    csv << row;
    csv.flush();
    const double per_it = wall / (it + 1 - start);
    if (!flags->has("quiet"))
      std::fprintf(stderr,
                   "iter %d/%d  samples %d  reward %.3f  conflicts %.3f  bytes/frame %.0f  t* %.0f "
                   " lambda %.3f  "
                   "transmit %.2f  %.0f decisions/s%s  %.0f s left\n",
                   it + 1, start + static_cast<int>(*iterations), st.samples, reward, ratio, bytes,
                   conv, st.lambda, decisions ? sent / decisions : 0.0,
                   collect_s > 0 ? decisions / collect_s : 0.0,
                   actors ? ("  experience gaps " + std::to_string(xc.gaps) + " missing " +
                             std::to_string(xc.missing))
                                .c_str()
                          : "",
                   per_it * (start + *iterations - it - 1));
    if (*select_every > 0 && (it + 1) % *select_every == 0) {
      // Greedy episodes on the selection seeds, in this process (whatever the mode).
      const auto [sa, sb] = *select_seeds;
      const int n = static_cast<int>(sb - sa + 1);
      std::vector<trainer::EpisodeOutcome> sel(n);
      trainer::parallel_for(n, static_cast<int>(*threads), [&](int e) {
        sel[e] = trainer::run_episode(*file, sa + e, m.policy(), true, e, reward_kind);
      });
      double r = 0, cost = 0, decided = 0, t_star = 0;
      for (const auto& e : sel) {
        r += e.mean_reward / n;
        t_star += static_cast<double>(e.convergence_frame) / n;
        for (const auto& d : e.decisions) cost += d.cost, ++decided;
      }
      const double per_decision_kb = decided ? cost / decided / 1000.0 : 0.0;
      const bool feasible = per_decision_kb <= cost_limit_kb;
      const bool better = !have_best || (feasible && !best_feasible) ||
                          (feasible == best_feasible &&
                           (feasible ? r > best_reward : per_decision_kb < best_cost_kb));
      if (better) {
        have_best = true;
        best_feasible = feasible;
        best_reward = r;
        best_cost_kb = per_decision_kb;
        if (auto st = m.policy().save((out / "best_policy.pb").string(), it + 1, g_command); !st) {
          std::cerr << "tacc_trainer: " << st.message() << "\n";
          return 1;
        }
      }
      selection << it + 1 << "," << r << "," << t_star << "," << 1000 * per_decision_kb << ","
                << (feasible ? 1 : 0) << "," << (better ? 1 : 0) << "\n";
      selection.flush();
    }
    if ((it + 1) % *every == 0)
      if (auto s = save_checkpoint(out, m, it + 1, *seed, agg, cost_limit_kb, reward_name); !s) {
        std::cerr << "tacc_trainer: " << s.message() << "\n";
        return 1;
      }
  }
  if (auto s = save_checkpoint(out, m, it, *seed, agg, cost_limit_kb, reward_name); !s) {
    std::cerr << "tacc_trainer: " << s.message() << "\n";
    return 1;
  }
  std::fprintf(stderr, "tacc_trainer: %d iterations; policy in %s\n", it,
               (out / "policy.pb").c_str());
  if (actors) {
    const auto& xc = actors->counters();
    std::fprintf(stderr,
                 "tacc_trainer: experience over DDS: %lld decisions in %lld episodes; %lld gaps, "
                 "%lld missing, %lld repeats, %lld invalid\n",
                 static_cast<long long>(xc.decisions), static_cast<long long>(xc.episodes),
                 static_cast<long long>(xc.gaps), static_cast<long long>(xc.missing),
                 static_cast<long long>(xc.repeats), static_cast<long long>(xc.invalid));
  }
  return g_stop ? 130 : 0;
}
