// tacc_launch: starts one emulation run (the channel plus one tacc_agent process per process
// node), supervises it and tears everything down: on completion, on Ctrl-C / SIGTERM, and when
// the channel dies. An agent that dies is reported and the run goes on without it (the channel
// marks it down). Each run takes a DDS domain of its own, held by a lock file for the run's
// lifetime, so two runs side by side never cross-talk.
// Exit codes: the channel's (0 done), 2 bad flags or scenario, 1 failure, 130 interrupted.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "agent/common/cli_flags.hpp"
#include "agent/common/json_output.hpp"
#include "agent/common/paths.hpp"
#include "agent/node/agent_node.hpp"
#include "agent/scenario/scenario.hpp"
#include "channel_emulator/engine/emulation.hpp"
#include "idl/run_summary.pb.h"
#include "launch/process/processes.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::atomic<int> g_signal{0};
void on_signal(int sig) { g_signal = sig; }

constexpr const char* kUsage =
    "usage: tacc_launch --scenario FILE --out DIR [--clock virtual|realtime] [--nodes "
    "process|virtual|mixed:K|scenario]\n"
    "         [--seed N] [--frames N] [--scale X] [--profile XML] [--barrier-timeout-ms MS]\n"
    "         [--discovery-timeout-s S] [--domain D] [--gate always|event|random:P|policy:FILE] "
    "[--quiet]\n";

int usage_error(const std::string& what) {
  std::cerr << "tacc_launch: " << what << "\n" << kUsage;
  return 2;
}

std::set<std::string> shm_entries() {
  std::set<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec))
    out.insert(e.path().filename().string());
  return out;
}

void print_table(const fs::path& summary_path) {
  tacc::idl::RunSummary s;
  if (!tacc::read_json_file(summary_path.string(), &s)) return;
  std::printf("\n%-28s %s\n", "scenario", s.scenario().c_str());
  std::printf("%-28s %s\n", "clock", s.clock().c_str());
  std::printf("%-28s %s (t* = %d of %d frames%s)\n", "conflict-free", s.converged() ? "yes" : "no",
              s.convergence_step(), s.episode_steps(), s.censored() ? ", censored" : "");
  std::printf("%-28s %.4f\n", "conflict ratio (eq. 19)", s.metrics().conflict_ratio());
  std::printf("%-28s %.1f B/frame\n", "overhead (eq. 20)", s.metrics().overhead_bytes_per_step());
  std::printf("%-28s %.4f\n", "total reward J (eq. 1)", s.metrics().total_reward());
  std::printf("%-28s %d\n", "unassigned tasks", s.metrics().unassigned_tasks());
  std::printf("%-28s %lld used (%.1f%% occupancy), %lld queue drops\n", "TDMA slots",
              static_cast<long long>(s.channel().slots_used()),
              100 * s.channel().mean_slot_occupancy(),
              static_cast<long long>(s.channel().queue_drops()));
  std::printf("%-28s %lld delivered, %lld lost on links\n", "deliveries",
              static_cast<long long>(s.channel().deliveries()),
              static_cast<long long>(s.channel().link_losses()));
  if (s.clock() == "realtime")
    std::printf("%-28s max %.2f ms, %lld late uplinks\n", "lag behind wall clock",
                1e3 * s.realtime().max_lag_s(), static_cast<long long>(s.channel().late_uplinks()));
  std::printf("%-6s %-8s %-6s %-7s %-6s %s\n", "node", "kind", "status", "rounds", "sent", "path");
  for (int i = 0; i < s.nodes_size(); ++i) {
    const auto& n = s.nodes(i);
    std::string path;
    for (const auto& a : s.assignments())
      if (a.agent() == n.node())
        for (int t : a.path()) path += std::to_string(t) + " ";
    std::printf("%-6d %-8s %-6s %-7d %-6d %s\n", n.node(), n.kind().c_str(), n.status().c_str(),
                n.rounds(), n.transmissions(), n.status() == "down" ? "(lost)" : path.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tacc;
  auto flags =
      Flags::parse(argc, argv,
                   {"scenario", "out", "clock", "nodes", "seed", "frames", "scale", "profile",
                    "barrier-timeout-ms", "discovery-timeout-s", "domain", "gate"},
                   {"quiet", "help"});
  if (!flags) return usage_error(flags.error().message);
  if (flags->has("help")) {
    std::cout << kUsage;
    return 0;
  }
  if (!flags->has("scenario") || !flags->has("out"))
    return usage_error("--scenario and --out are required");
  const std::string scenario_path = fs::absolute(*flags->get("scenario")).string();
  auto file = agent::load_scenario_file(scenario_path);
  if (!file) {
    std::cerr << "tacc_launch: " << file.error().message << "\n";
    return 2;
  }
  auto seed = flags->get_uint64("seed", file->seed());
  if (!seed) return usage_error(seed.error().message);
  auto resolved = agent::resolve_scenario(*file, *seed);
  if (!resolved) {
    std::cerr << "tacc_launch: " << scenario_path << ": invalid scenario:\n"
              << resolved.error().message << "\n";
    return 2;
  }
  const std::string nodes_spec = flags->get_or("nodes", "process");
  auto kinds = channel::parse_node_kinds(nodes_spec, *resolved);
  if (!kinds) return usage_error(kinds.error().message);
  const std::string clock = flags->get_or("clock", "virtual");
  if (clock != "virtual" && clock != "realtime")
    return usage_error("--clock: must be virtual or realtime, got '" + clock + "'");
  auto fixed_domain = flags->get_int("domain", -1, -1, 232);
  if (!fixed_domain) return usage_error(fixed_domain.error().message);

  const fs::path out = fs::absolute(*flags->get("out"));
  std::error_code ec;
  fs::create_directories(out / "logs", ec);
  if (ec) {
    std::cerr << "tacc_launch: cannot create " << out << ": " << ec.message() << "\n";
    return 1;
  }

  launch::DomainLock lock;
  if (!lock.acquire(static_cast<int>(*fixed_domain))) {
    if (*fixed_domain >= 0)
      std::cerr << "tacc_launch: DDS domain " << *fixed_domain << " is in use by another run\n";
    else
      std::cerr << "tacc_launch: no free DDS domain (1-232)\n";
    return 1;
  }
  const uint64_t run_id = launch::new_run_id();

  const fs::path bin = tacc::self_dir();
  std::vector<std::string> common{"--scenario", scenario_path,
                                  "--domain",   std::to_string(lock.domain()),
                                  "--run-id",   std::to_string(run_id)};
  if (auto p = flags->get("profile")) {
    common.push_back("--profile");
    common.push_back(fs::absolute(*p).string());
  }
  if (auto g = flags->get("gate")) {
    auto parsed = agent::parse_gate(*g);  // refuse a bad gate before starting anything
    if (!parsed) return usage_error(parsed.error().message);
    std::string spec = *g;
    if (spec.rfind("policy:", 0) == 0) spec = "policy:" + fs::absolute(spec.substr(7)).string();
    common.push_back("--gate");
    common.push_back(spec);
  }
  std::vector<std::string> channel_args{(bin / "tacc_channel").string()};
  channel_args.insert(channel_args.end(), common.begin(), common.end());
  for (const char* f : {"frames", "scale", "barrier-timeout-ms", "discovery-timeout-s"})
    if (auto v = flags->get(f)) {
      channel_args.push_back(std::string("--") + f);
      channel_args.push_back(*v);
    }
  channel_args.insert(channel_args.end(), {"--seed", std::to_string(*seed), "--nodes", nodes_spec,
                                           "--clock", clock, "--out", out.string()});
  if (flags->has("quiet")) channel_args.push_back("--quiet");

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);

  const auto shm_before = shm_entries();
  std::map<pid_t, std::string> children;
  const pid_t channel = launch::spawn(channel_args, {});
  if (channel < 0) return 1;
  children[channel] = "channel";
  int process_nodes = 0;
  for (int a = 0; a < resolved->num_agents(); ++a) {
    if ((*kinds)[a] != agent::NodeKind::kProcess) continue;
    std::vector<std::string> args{(bin / "tacc_agent").string(), "--node", std::to_string(a)};
    args.insert(args.end(), common.begin(), common.end());
    const pid_t pid = launch::spawn(args, out / "logs" / ("agent_" + std::to_string(a) + ".log"));
    if (pid < 0) {
      std::fprintf(stderr, "tacc_launch: agent %d not started; the channel will mark it down\n", a);
      continue;
    }
    children[pid] = "agent " + std::to_string(a);
    ++process_nodes;
  }
  {
    std::ofstream pids(out / "logs" / "pids.txt");
    for (const auto& [pid, name] : children) pids << name << " " << pid << "\n";
  }
  if (!flags->has("quiet"))
    std::fprintf(
        stderr,
        "tacc_launch: run %016llx on DDS domain %d: channel + %d agent processes, %s clock\n",
        static_cast<unsigned long long>(run_id), lock.domain(), process_nodes, clock.c_str());

  int channel_status = -1;
  bool terminating = false;
  Clock::time_point term_sent{}, kill_at{};
  auto signal_all = [&](int sig) {
    for (auto& [pid, name] : children)
      if (pid > 0) kill(pid, sig);
  };
  while (!children.empty()) {
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      const std::string name = children.count(pid) ? children[pid] : "child";
      children.erase(pid);
      if (pid == channel) {
        channel_status = status;
        if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0) && !g_signal)
          std::fprintf(stderr, "tacc_launch: the channel %s; stopping the agents\n",
                       launch::describe_status(status).c_str());
        if (!terminating) {  // agents stop on the channel's stop command; give them a moment
          terminating = true;
          term_sent = Clock::now() + std::chrono::seconds(3);
          kill_at = term_sent + std::chrono::seconds(3);
        }
      } else if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0) && !terminating) {
        std::fprintf(stderr, "tacc_launch: %s %s; the run goes on without it\n", name.c_str(),
                     launch::describe_status(status).c_str());
      }
      continue;
    }
    if (g_signal && !terminating) {
      std::fprintf(stderr, "tacc_launch: interrupted; stopping the run\n");
      signal_all(SIGTERM);
      terminating = true;
      term_sent = Clock::now();
      kill_at = term_sent + std::chrono::seconds(5);
    }
    if (terminating && Clock::now() >= term_sent && term_sent != Clock::time_point{}) {
      signal_all(SIGTERM);
      term_sent = Clock::time_point::max();
    }
    if (terminating && Clock::now() >= kill_at) {
      signal_all(SIGKILL);
      kill_at = Clock::time_point::max();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  // Fast DDS leaves files in /dev/shm when a process is killed (with its shared-memory transport
  // or data sharing, both off in the shipped profiles). Report what appeared during the run; it is
  // not removed, since it may belong to another run started meanwhile.
  for (const auto& e : shm_entries())
    if (!shm_before.count(e) &&
        (e.rfind("fast", 0) == 0 || e.find("fastrtps") != std::string::npos))
      std::fprintf(
          stderr,
          "tacc_launch: /dev/shm/%s appeared during the run (a DDS profile with shared memory?)\n",
          e.c_str());

  if (g_signal) return 130;
  if (!(WIFEXITED(channel_status) && WEXITSTATUS(channel_status) == 0)) {
    if (WIFEXITED(channel_status)) return WEXITSTATUS(channel_status) == 2 ? 2 : 1;
    return 1;
  }
  if (!flags->has("quiet")) print_table(out / "summary.json");
  return 0;
}
