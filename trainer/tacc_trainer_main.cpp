// tacc_trainer: trains the communication gate with MOCPO from spliced asynchronous experience.
// The flags, their descriptions and defaults: trainer/training/training_flags.cpp (--help).
// --iterations N is the run's total: a fresh run trains N iterations, a resumed one until
// iteration N (default: the checkpoint's total). --resume continues DIR's run from
// DIR/checkpoint.pb: every setting that shapes the run comes from it (--scenario may be left
// out), a flag that contradicts it is refused (exit 2), and training.csv and selection.csv are
// cut back to its iteration (a crash between checkpoints repeats no row). A fresh run refuses a
// DIR that holds a run; --force removes that run's files first (trainer/training/run_files.hpp).
// --reward conflicts (the default) charges every frame's conflicts; eq3 is the paper's eq. 3,
// whose episode sum telescopes to zero.
// --select-every K: every K iterations the policy is run greedily on the selection seeds (default
// 900001-900010: neither training nor evaluation seeds) and DIR/best_policy.pb keeps the best so
// far among the candidates that converge on every selection seed: among the policies within the
// cost limit the one with the highest episode reward, else the cheapest (DIR/selection.csv has
// every candidate). The final iterate is not always the best. The closing line names the policy
// to use and warns when it never converged or never transmitted.
// --family FILE instead of --scenario: every episode draws its scenario from the family
// (agent/scenario/scenario_family.hpp) by its seed, the selection seeds too (held-out draws);
// selection every 10 iterations is then the default.
// inprocess: the episodes run in this process on T threads. dds: the actor-learner deployment
// (trainer/dds/dds_actors.hpp): one tacc_agent process per UAV, experience and policy weights over
// DDS, episodes one after another; the same seeds give the same experience as inprocess.
// --restarts K (in process): K independent runs, restart r with seed K (S - 1) + r in
// DIR/restart_r/, at once on the threads; the best of their selected policies, judged again on the
// selection seeds, becomes DIR/best_policy.pb (DIR/restarts.csv): trainer/training/restarts.hpp.
// --swarms K: K such deployments in parallel, each on a DDS domain of its own, episode e of an
// iteration on swarm e mod K (the same experience again); DIR/logs/swarm_S/agent_N.log and
// DIR/swarms.csv (each swarm's experience counters per iteration) when K > 1.
// Writes DIR/training.csv (one row per iteration), DIR/policy.pb and DIR/checkpoint.pb (every K
// iterations, at the end and on Ctrl-C), and in dds mode DIR/logs/agent_N.log. Exit codes:
// 0 done, 2 bad input, 1 failure, 130 interrupted (after checkpointing).
// The run itself: trainer/training/training_run.hpp.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agent/common/version.hpp"
#include "trainer/dds/dds_actors.hpp"
#include "agent/scenario/scenario.hpp"
#include "trainer/training/checkpoint.hpp"
#include "trainer/training/restarts.hpp"
#include "trainer/training/run_settings.hpp"
#include "trainer/training/training_flags.hpp"
#include "trainer/training/training_run.hpp"

namespace {

using namespace tacc;
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

int usage_error(const std::string& what) {
  std::cerr << "tacc_trainer: " << what << "\n" << trainer::trainer_tool_flags().usage();
  return 2;
}

// Every --swarms check, before TrainingRun::open touches the run's files (resuming, it cuts them
// back to the checkpoint and notes the resume in training.csv): K within the episodes per
// iteration and the machine's capacity for K swarms of the scenario's agents, both as open() will
// settle them (resuming, the checkpoint's unless given). A checkpoint or scenario that cannot be
// read is left to open() to report.
Status check_swarms_before_open(int swarms, const trainer::TrainingOptions& given) {
  trainer::TrainingOptions o = given;
  if (given.resume) {
    auto c = trainer::Checkpoint::load(given.out_dir / "checkpoint.pb");
    if (!c) return {};
    auto resolved = trainer::resumed_options(given, *c);
    if (!resolved) return {};
    o = std::move(*resolved);
  }
  if (auto st = trainer::check_swarms_for_episodes(swarms, o.episodes_per_iteration); !st)
    return st;
  if (swarms == 1) return {};
  auto file = agent::load_scenario_file(o.scenario_path);
  if (!file) return {};
  auto probe = agent::resolve_scenario(*file, o.seed);
  if (!probe) return {};
  return trainer::check_swarm_capacity(swarms, probe->num_agents(), trainer::machine_limits());
}

int finish(const Status& st) {
  if (st) return 0;
  std::cerr << "tacc_trainer: " << st.message() << "\n";
  return exit_code(st.error());
}

}  // namespace

static int tool_main(int argc, char** argv) {
  auto command = trainer::parse_trainer_flags(argc, argv);
  if (!command) return usage_error(command.error().message);
  if (command->version) {
    std::cout << version_line("tacc_trainer");
    return 0;
  }
  if (command->help) {
    std::cout << trainer::trainer_tool_flags().help();
    return 0;
  }
  trainer::TrainingOptions& o = command->training;
  o.trained_by = "tacc_trainer";  // the command line, recorded in the policies it writes
  for (int i = 1; i < argc; ++i) o.trained_by += std::string(" ") + argv[i];
  o.command_line = command_line(argc, argv);
  trainer::TrainingOutput output;
  output.note = [](const std::string& s) { std::fprintf(stderr, "tacc_trainer: %s\n", s.c_str()); };
  if (!command->quiet)
    output.progress = [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); };
  if (command->dds)
    if (auto st = check_swarms_before_open(command->swarms, o); !st) return finish(st);
  if (!command->dds) {  // --restarts (trainer/training/restarts.hpp)
    auto restarts = trainer::restarts_to_run(o.out_dir, o.resume, command->restarts,
                                             command->restarts_given);
    if (!restarts) return finish(restarts.error());
    if (*restarts > 1) {
      std::signal(SIGINT, on_signal);
      std::signal(SIGTERM, on_signal);
      return finish(trainer::run_restarts(o, *restarts, output, &g_stop));
    }
    if (o.given_flags.count("combine") || o.given_flags.count("news-fits"))
      return finish(Error::invalid_argument(
          "--combine and --news-fits say what a run of restarts delivers, and " +
          o.out_dir.string() + " holds a single run"));
  }
  auto run = trainer::TrainingRun::open(o, output, &g_stop);
  if (!run) return finish(run.error());
  const trainer::TrainingOptions& settled = (*run)->options();  // the checkpoint's when resuming

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::unique_ptr<trainer::EpisodeSource> source;
  if (command->dds) {
    const int k = command->swarms;
    trainer::DdsActorOptions ao;
    ao.scenario_path = settled.scenario_path;
    ao.profile = command->profile;
    ao.security = command->security;
    ao.timeout_s = command->dds_timeout_s;
    std::optional<launch::HostsFile> hosts_file;
    if (!command->hosts.empty()) {  // swarm s placed by for_swarm(s)
      std::vector<std::string> scenario_hosts;  // each agent's `host` field
      for (const auto& a : (*run)->scenario().agents()) scenario_hosts.push_back(a.host());
      auto hosts = launch::load_hosts_file(
          command->hosts,
          std::vector<agent::NodeKind>(scenario_hosts.size(), agent::NodeKind::kProcess),
          scenario_hosts);
      if (!hosts) return finish(hosts.error());
      if (auto st = launch::resolve_prefixes(command->hosts, *hosts); !st) return finish(st);
      if (auto st = trainer::check_trainer_hosts(command->hosts, *hosts,
                                                 trainer::local_ipv4_addresses(), k);
          !st)
        return finish(st);
      hosts_file = std::move(*hosts);
    }
    // Each swarm on a DDS domain of its own (its own run id, security directory and logs); they
    // start one after another (the agents learn their domain from their own environment).
    std::vector<std::unique_ptr<trainer::DdsActorLearner>> swarms;
    for (int s = 0; s < k; ++s) {
      ao.log_dir = k == 1 ? o.out_dir / "logs" : o.out_dir / "logs" / ("swarm_" + std::to_string(s));
      ao.domain = command->domain < 0 ? -1 : command->domain + s;
      if (hosts_file) ao.hosts = launch::for_swarm(*hosts_file, s);
      auto actors = trainer::DdsActorLearner::start((*run)->scenario(), settled.seed, ao, &g_stop);
      if (!actors)  // a deployment that does not come up is a failure of the run, not bad input
        return finish(Error{g_stop ? Code::kInterrupted : Code::kUnavailable,
                            "--mode dds: " +
                                (k == 1 ? "" : "swarm " + std::to_string(s) + ": ") +
                                actors.error().message});
      std::fprintf(stderr, "tacc_trainer: %s%d agent processes on DDS domain %d (logs in %s)%s\n",
                   k == 1 ? "" : ("swarm " + std::to_string(s) + ": ").c_str(),
                   (*actors)->num_agents(), (*actors)->domain(), ao.log_dir.c_str(),
                   ao.hosts ? (", on " + std::to_string(ao.hosts->hosts.size()) +
                               " hosts (discovery server " +
                               ao.hosts->hosts[ao.hosts->channel_host].address + ":" +
                               std::to_string(7100 + (*actors)->domain()) + ")" +
                               (ao.security ? ", DDS Security on" : ""))
                                  .c_str()
                            : "");
      swarms.push_back(std::move(*actors));
    }
    auto remote = std::make_unique<trainer::RemoteEpisodes<trainer::DdsActorLearner>>(
        std::move(swarms), settled.seed, settled.reward, &g_stop);
    if (auto st = remote->record_swarms(o.out_dir / "swarms.csv", settled.resume,
                                        (*run)->start_iteration());
        !st)
      return finish(st);
    source = std::move(remote);
  } else {
    source = std::make_unique<trainer::InProcessEpisodes>(
        (*run)->episode_scenarios(), settled.seed, settled.threads, settled.reward);
  }
  return finish((*run)->run(*source));
}

int main(int argc, char** argv) { return tacc::guarded_main("tacc_trainer", argc, argv, tool_main); }
