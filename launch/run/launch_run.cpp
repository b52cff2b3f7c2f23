#include "launch/run/launch_run.hpp"

#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "agent/common/json_output.hpp"
#include "agent/common/log.hpp"
#include "agent/common/paths.hpp"
#include "agent/common/version.hpp"
#include "agent/gate/gate_flags.hpp"
#include "agent/node/agent_node.hpp"
#include "channel_emulator/dds/channel_run.hpp"
#include "channel_emulator/engine/emulation.hpp"
#include "channel_emulator/engine/run_flags.hpp"
#include "channel_emulator/metrics/run_verdict.hpp"
#include "idl/run_summary.pb.h"
#include "launch/process/process_runner.hpp"
#include "launch/process/supervisor.hpp"
#include "launch/run/launch_flags.hpp"

namespace tacc::launch {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using std::chrono::seconds;

namespace {

std::string quoted(const fs::path& p) {
  std::ostringstream s;
  s << p;
  return s.str();
}

}  // namespace

Result<LaunchOptions> launch_options(const Flags& flags) {
  if (!flags.has("scenario") || !flags.has("out"))
    return Error::invalid_argument("--scenario and --out are required");
  LaunchOptions o;
  o.scenario = *flags.get("scenario");
  o.out = *flags.get("out");
  o.clock = flags.get_or("clock", o.clock);
  o.nodes = flags.get_or("nodes", o.nodes);
  o.profile = flags.get("profile");
  o.hosts = flags.get("hosts");
  o.gate = flags.get("gate");
  o.quiet = flags.has("quiet");
  // The channel's own flags are checked here, with the channel's ranges, so that a bad one is
  // refused before any process starts; they are passed on as given.
  if (auto forwarded = channel::parse_forwarded_run_flags(flags); !forwarded)
    return forwarded.error();
  for (const char* f :
       {"frames", "scale", "barrier-timeout-ms", "discovery-timeout-s", "lookahead"})
    if (auto v = flags.get(f)) o.channel_flags.emplace_back(f, *v);
  if (flags.has("seed")) {
    auto seed = flags.get_uint64("seed", 0);
    if (!seed) return seed.error();
    o.seed = *seed;
  }
  auto domain = flags.get_int("domain", o.domain, -1, 232);
  if (!domain) return domain.error();
  o.domain = static_cast<int>(*domain);
  if (auto security = flags.get("security")) {
    if (*security != "on" && *security != "off")
      return Error::invalid_argument("--security: must be on or off, got '" + *security + "'");
    o.security = *security == "on";
  }
  return o;
}

Result<std::unique_ptr<LaunchRun>> LaunchRun::create(const LaunchOptions& options) {
  std::unique_ptr<LaunchRun> run(new LaunchRun());
  run->options_ = options;
  std::error_code ec;
  const std::string scenario_path = fs::absolute(options.scenario, ec).string();
  auto file = agent::load_scenario_file(scenario_path);
  if (!file) return file.error();
  const uint64_t seed = options.seed.value_or(file->seed());
  auto resolved = agent::resolve_scenario(*file, seed);
  if (!resolved)
    return Error{resolved.error().code,
                 scenario_path + ": invalid scenario:\n" + resolved.error().message};
  run->scenario_ = std::move(*resolved);
  auto kinds = channel::parse_node_kinds(options.nodes, run->scenario_);
  if (!kinds) return kinds.error();
  run->kinds_ = std::move(*kinds);
  if (options.clock != "virtual" && options.clock != "realtime")
    return Error::invalid_argument("--clock: must be virtual or realtime, got '" + options.clock +
                                   "'");
  if (options.profile)  // every process would refuse it, after the launcher started them all
    if (auto st = check_profile_file(*options.profile); !st) return st.error();
  if (options.hosts) {
    if (options.profile)
      return Error::invalid_argument(
          "--hosts: not with --profile (the hosts file gives every process its addresses)");
    std::vector<std::string> scenario_hosts;  // each agent's `host` field
    for (const auto& a : file->agents()) scenario_hosts.push_back(a.host());
    auto hosts = load_hosts_file(*options.hosts, run->kinds_, scenario_hosts);
    if (!hosts) return hosts.error();
    if (auto [h, where] = first_swarms_key(*hosts); h >= 0)
      return Error::invalid_argument("--hosts: " + *options.hosts + ": " + where +
                                     ": for tacc_trainer --swarms (tacc_launch runs one swarm)");
    if (auto st = resolve_prefixes(*options.hosts, *hosts); !st) return st.error();
    run->hosts_ = std::move(*hosts);
  }
  std::optional<agent::GateFlag> gate;
  if (options.gate) {  // refuse a bad gate before starting anything
    auto parsed = agent::parse_gate_flag(*options.gate);
    if (!parsed) return parsed.error();
    gate = std::move(*parsed);
  }

  run->out_ = fs::absolute(options.out, ec);
  fs::create_directories(run->out_ / "logs", ec);
  if (ec) return Error::io_error("cannot create " + quoted(run->out_) + ": " + ec.message());
  if (!run->lock_.acquire(options.domain))
    return Error::unavailable(options.domain >= 0 ? "DDS domain " + std::to_string(options.domain) +
                                                        " is in use by another run"
                                                  : std::string("no free DDS domain (1-232)"));
  run->run_id_ = new_run_id();

  const fs::path bin = options.bin_dir.empty() ? tacc::self_dir() : options.bin_dir;
  for (agent::NodeKind k : run->kinds_)
    run->remote_ = run->remote_ || k == agent::NodeKind::kRemote;
  // Secured by default wherever the swarm leaves this machine: remote nodes or other hosts.
  run->security_ = options.security.value_or(run->remote_ || run->hosts_.has_value());
  run->bin_ = bin;
  // The domain and the run id are not on the children's command lines (ps shows those to every
  // local user): run() passes them in the environment (agent/dds/security.hpp).
  std::vector<std::string>& common = run->common_args_;
  common = {"--scenario", scenario_path};
  if (options.profile) {
    common.push_back("--profile");
    common.push_back(fs::absolute(*options.profile, ec).string());
  }
  if (gate) {
    // A policy file by its absolute path (the children may run elsewhere); policy:topic, which
    // names no file, as it is.
    std::string spec = gate->spec;
    if (gate->options.policy) spec = "policy:" + fs::absolute(spec.substr(7), ec).string();
    common.push_back("--gate");
    common.push_back(spec);
  }
  std::vector<std::string>& channel_args = run->channel_args_;
  const Host* channel_host = run->hosts_ ? &run->hosts_->hosts[run->hosts_->channel_host] : nullptr;
  if (channel_host) channel_args = channel_host->prefix;
  channel_args.push_back((run->bin_dir(channel_host) / "tacc_channel").string());
  channel_args.insert(channel_args.end(), common.begin(), common.end());
  if (channel_host) channel_args.insert(channel_args.end(), {"--interface", channel_host->address});
  for (const auto& [flag, value] : options.channel_flags) {
    channel_args.push_back("--" + flag);
    channel_args.push_back(value);
  }
  channel_args.insert(channel_args.end(), {"--seed", std::to_string(seed), "--nodes", options.nodes,
                                           "--clock", options.clock, "--out", run->out_.string()});
  if (options.quiet) channel_args.push_back("--quiet");
  return run;
}

fs::path LaunchRun::bin_dir(const Host* host) const {
  return host ? host_bin_dir(*host, bin_) : bin_;
}

std::vector<std::string> LaunchRun::agent_command(int a) const {
  if (hosts_) return remote_agent_command(*hosts_, a, prefix_env_, bin_, common_args_);
  std::vector<std::string> args{(bin_ / "tacc_agent").string(), "--node", std::to_string(a)};
  args.insert(args.end(), common_args_.begin(), common_args_.end());
  return args;
}

Status LaunchRun::make_security() {
  std::error_code ec;
  if (remote_ || hosts_) {  // other machines read it: kept with the run, at a path they share
    security_dir_ = out_ / "security";
    fs::remove_all(security_dir_, ec);  // an earlier run's CA is not this run's
  } else {
    char tmpl[] = "/tmp/tacc-security-XXXXXX";
    if (!mkdtemp(tmpl)) return Error::io_error("cannot create a security directory in /tmp");
    security_dir_ = tmpl;
    security_dir_temporary_ = true;
  }
  const std::vector<std::string> args{(bin_ / "tacc_security").string(), "--out",
                                      security_dir_.string(), "--agents",
                                      std::to_string(scenario_.num_agents())};
  const fs::path log = out_ / "logs" / "security.log";
  const int status = run_to_completion(args, log);
  if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    return Error::unavailable("--security on: tacc_security " + describe_status(status) + ": " +
                              text.str());
  }
  setenv("TACC_DDS_SECURITY", security_dir_.c_str(), 1);
  if (remote_)
    report("DDS Security: the run's CA, certificates and permissions are in " +
           quoted(security_dir_) +
           "; a remote node N needs ca.cert.pem, governance.p7s, node_N.cert.pem, node_N.key.pem "
           "and permissions_node_N.p7s (tacc_agent --security DIR)");
  return {};
}

void LaunchRun::report(const std::string& line) const {
  if (options_.report)
    options_.report(line);
  else
    log::info("launch", "%s", line.c_str());
}

Status LaunchRun::run(const std::atomic<int>* interrupted) {
  auto signalled = [&] { return interrupted && interrupted->load() != 0; };
  // A summary left by an earlier run in this directory must not pass for this run's.
  std::error_code ec;
  fs::remove(summary_path(), ec);
  setenv("TACC_DDS_DOMAIN", std::to_string(lock_.domain()).c_str(), 1);
  setenv("TACC_RUN_ID", std::to_string(run_id_).c_str(), 1);
  unsetenv("TACC_DDS_SECURITY");
  struct RemoveTemporary {
    const LaunchRun* run;
    ~RemoveTemporary() {
      std::error_code e;
      if (run->security_dir_temporary_) fs::remove_all(run->security_dir_, e);
    }
  } remove_temporary{this};
  if (security_)
    if (auto st = make_security(); !st) {
      report(st.message());
      return st;
    }
  // A command prefix (ssh) may not pass the environment on: what the run's processes read from it
  // goes on the command line after the prefix, through env(1).
  if (hosts_) {
    prefix_env_ =
        env_after_prefix(lock_.domain(), run_id_, security_ ? security_dir_.string() : "");
    const Host& ch = hosts_->hosts[hosts_->channel_host];
    if (!ch.prefix.empty())
      channel_args_.insert(channel_args_.begin() + static_cast<std::ptrdiff_t>(ch.prefix.size()),
                           prefix_env_.begin(), prefix_env_.end());
  }
  Supervisor children;
  if (!options_.command_line.empty()) announce_launcher(options_.command_line);
  // The run starts now: the channel measures its start-up (summary.json's startup_s) from here.
  const auto started = std::chrono::steady_clock::now().time_since_epoch();
  setenv(
      channel::kRunStartedEnv,
      std::to_string(std::chrono::duration_cast<std::chrono::nanoseconds>(started).count()).c_str(),
      1);
  // In the order started (pids wrap around, so their order is not the start order).
  std::vector<std::pair<std::string, pid_t>> started_children;
  const pid_t channel = children.start("channel", channel_args_, {});
  if (channel < 0) return Error::unavailable("cannot start " + channel_args_[0]);
  started_children.emplace_back("channel", channel);
  int process_nodes = 0;
  for (int a = 0; a < scenario_.num_agents(); ++a) {
    if (kinds_[a] != agent::NodeKind::kProcess) continue;
    const std::vector<std::string> args = agent_command(a);
    const fs::path log = out_ / "logs" / ("agent_" + std::to_string(a) + ".log");
    const pid_t pid = children.start("agent " + std::to_string(a), args, log);
    if (pid < 0) {
      report("agent " + std::to_string(a) + " not started; the channel will mark it down");
      continue;
    }
    started_children.emplace_back("agent " + std::to_string(a), pid);
    ++process_nodes;
  }
  {
    std::ofstream pids(out_ / "logs" / "pids.txt");
    for (const auto& [name, pid] : started_children) pids << name << " " << pid << "\n";
  }
  if (hosts_)  // which process ran where (pids.txt has the pids of the commands started here)
    if (auto st = write_placement(out_ / "logs" / "hosts.txt", *hosts_, kinds_); !st)
      report(st.message());
  if (!options_.quiet) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "run %016llx on DDS domain %d: channel + %d agent processes, %s clock%s",
                  static_cast<unsigned long long>(run_id_), lock_.domain(), process_nodes,
                  options_.clock.c_str(), security_ ? ", DDS Security on" : "");
    std::string text = line;
    if (hosts_) {
      const Host& ch = hosts_->hosts[hosts_->channel_host];
      text += ", on " + std::to_string(hosts_->hosts.size()) + " hosts (discovery server " +
              ch.address + ":" + std::to_string(7100 + lock_.domain()) +  // discovery.hpp
              " on " + ch.name + ")";
    }
    report(text);
  }

  int channel_status = -1;
  while (children.running() > 0) {
    for (const ChildExit& e : children.poll()) {
      if (e.pid == channel) {
        channel_status = e.status;
        // Exit code 1 with a summary is a run that failed; reported below with its reasons.
        const bool judged =
            WIFEXITED(e.status) && WEXITSTATUS(e.status) == 1 && fs::exists(summary_path());
        if (!e.clean() && !signalled() && !judged)
          report("the channel " + describe_status(e.status) + "; stopping the agents");
        // The agents stop on the channel's stop command; give them a moment.
        children.tear_down(seconds(3), seconds(3));
      } else if (!e.clean() && !children.tearing_down()) {
        report(e.name + " " + describe_status(e.status) + "; the run goes on without it");
      }
    }
    if (signalled() && !children.tearing_down()) {
      report("interrupted; stopping the run");
      children.tear_down(milliseconds(0), seconds(5));
    }
    std::this_thread::sleep_for(milliseconds(10));
  }

  // Fast DDS leaves files in /dev/shm when a process is killed (its shared-memory transport):
  // removed, as far as no live process uses them (launch/process/dds_shm.hpp).
  if (const auto removed = children.remove_dead_dds_files(); !removed.empty() && !options_.quiet)
    report("removed " + std::to_string(removed.size()) +
           " Fast DDS files that killed processes left in /dev/shm");

  if (signalled()) return Error::interrupted("interrupted");
  idl::RunSummary summary;
  const bool summarised = WIFEXITED(channel_status) &&
                          (WEXITSTATUS(channel_status) == 0 || WEXITSTATUS(channel_status) == 1) &&
                          read_json_file(summary_path().string(), &summary);
  if (summarised && summary.startup().dds_nodes() > 0 && !options_.quiet) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "start-up: %d DDS nodes (%s discovery) connected after %.2f s, ready for frame "
                  "1 after %.2f s (startup_s)",
                  summary.startup().dds_nodes(), summary.startup().discovery().c_str(),
                  summary.startup().connected_s(), summary.startup_s());
    report(line);
  }
  // A run that could not do its job: the channel wrote the summary and exited 1.
  if (summarised && WEXITSTATUS(channel_status) == 1 && summary.failed()) {
    std::string why;
    for (const auto& r : summary.invalid_reasons()) why += (why.empty() ? "" : "; ") + r;
    report("the run failed (not a result): " + why);
    return Error::unavailable("the run failed: " + why);
  }
  if (!(WIFEXITED(channel_status) && WEXITSTATUS(channel_status) == 0)) {
    const std::string what = "the channel " + describe_status(channel_status);
    if (WIFEXITED(channel_status) && WEXITSTATUS(channel_status) == 2)
      return Error::invalid_argument(what);
    return Error::unavailable(what);
  }
  // Some nodes never took part: the run went on without them (its summary says it is invalid),
  // but the swarm the scenario describes did not start.
  if (summarised && summary.never_connected_size() > 0) {
    const std::vector<int> never(summary.never_connected().begin(),
                                 summary.never_connected().end());
    const std::string what =
        "the swarm did not start: " + std::string(never.size() == 1 ? "node " : "nodes ") +
        channel::node_list(never) + " never connected (" + std::to_string(never.size()) + " of " +
        std::to_string(summary.nodes_size()) + " nodes; see " + quoted(out_ / "logs") + ")";
    report(what);
    return Error::unavailable(what);
  }
  return {};
}

}  // namespace tacc::launch
