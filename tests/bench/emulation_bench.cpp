// tacc_bench_emulation: emulated frames per second, speed-up over real time (22.08 ms per frame),
// start-up time, threads and memory per node, for swarms of 10, 30 and 100 nodes, as virtual
// nodes inside the channel and as agent processes over DDS (with the lookahead frame protocol
// and without it, and optionally with the binaries of another build, e.g. main's), next to the
// ceiling of this machine: a raw barrier with the same number of processes (one UDP datagram on
// loopback from a coordinator to each process and one back per round, the star of the frame
// barrier without any payload or consensus work). Everything in one run, interleaved, so the
// ratios are side by side. Random scenarios with twice as many tasks as agents. A benchmark, not
// a test: it prints figures and asserts nothing.
//   tacc_bench_emulation [--agents 10,30,100] [--virtual-frames N] [--process-frames N]
//                        [--raw-rounds N] [--seed S] [--baseline-bin DIR] [--modes LIST]
//                        [--qos FILE]
// --modes: a comma list of virtual, lookahead, frame (lookahead off), udp and shm (lookahead with
// TACC_DDS_TRANSPORT=udp: the topics over UDP loopback, or =shm, the default: through shared
// memory), baseline (DIR's binaries), raw; default all of them but udp and shm that apply.
// qos: lookahead with TACC_DDS_QOS=FILE (--qos), another endpoint QoS file with this build's
// binaries (e.g. the shipped tacc_qos.xml of another commit), interleaved in the same run.
#include <arpa/inet.h>
#include <fcntl.h>
#include <google/protobuf/util/json_util.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "agent/common/cli_flags.hpp"
#include "agent/common/json_output.hpp"
#include "agent/scenario/scenario_generator.hpp"
#include "idl/run_summary.pb.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kFrameS = 0.02208;

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    dup2(fd, 1);
    dup2(fd, 2);
  }
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  execv(argv[0], argv.data());
  _exit(127);
}

int threads_of(pid_t pid) {
  std::error_code ec;
  int n = 0;
  for (auto it = fs::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec);
       !ec && it != fs::directory_iterator(); it.increment(ec))
    ++n;
  return n;
}

// Voluntary context switches of every thread of these processes so far (/proc/PID/task/*/status).
double switches_now(const std::vector<pid_t>& pids) {
  double total = 0.0;
  for (pid_t pid : pids) {
    std::error_code ec;
    for (auto it = fs::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec);
         !ec && it != fs::directory_iterator(); it.increment(ec)) {
      std::ifstream status(it->path() / "status");
      for (std::string line; std::getline(status, line);)
        if (line.rfind("voluntary_ctxt_switches:", 0) == 0) {
          total += std::strtod(line.c_str() + 24, nullptr);
          break;
        }
    }
  }
  return total;
}

double cpu_s(const struct rusage& ru) {
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-6;
}

// Waits for pid; its peak RSS in MiB, and (if given) adds its CPU time (user + system, s) and its
// voluntary context switches (a thread going to sleep: each is a wakeup later).
double wait_rss_mib(pid_t pid, int* code, double* cpu = nullptr, double* switches = nullptr) {
  int status = 0;
  struct rusage ru {};
  wait4(pid, &status, 0, &ru);
  *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (cpu) *cpu += cpu_s(ru);
  if (switches) *switches += static_cast<double>(ru.ru_nvcsw);
  return ru.ru_maxrss / 1024.0;
}

tacc::idl::RunSummary read_summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  std::stringstream s;
  s << in.rdbuf();
  tacc::idl::RunSummary out;
  (void)google::protobuf::util::JsonStringToMessage(s.str(), &out);
  return out;
}

struct Row {
  double fps = 0.0;
  double startup_s = 0.0;
  double round_trips_per_frame = -1.0;  // -1: not reported (virtual, raw, an old build)
  double silent_share = -1.0;
  int threads_agent = 0;  // the most seen in agent 0 during the run
  int threads_channel = 0;
  double rss_agent_mib = 0.0;  // mean peak RSS of one agent process
  double rss_channel_mib = 0.0;
  // CPU time (user + system) of the channel and every agent over the whole run (start-up
  // included), per frame, in ms: the cost of a frame, which a loaded machine changes far less
  // than the wall time. raw: per round, the hub's thread over the rounds and every child's whole
  // life (a round is one round trip to each of the n processes). -1: not measured.
  double cpu_ms_per_frame = -1.0;
  // Voluntary context switches of all those processes per frame (start-up included): how often
  // a thread slept and had to be woken, which sets most of a frame's cost here. -1: not measured.
  double switches_per_frame = -1.0;
  // The same in the frame loop alone: sampled every 250 ms over the middle 70% of the loop (the
  // summary's start-up and wall time place it), every thread of the channel and the agents. -1:
  // not measured (virtual, raw, a loop too short for two samples).
  double loop_switches_per_frame = -1.0;
  int frames = 0;
  int lost = 0;
  bool ok = true;
};

// One emulation run: tacc_channel with `n` nodes of `nodes` kind and (for process) n tacc_agent
// processes from `bin`.
Row run_emulation(const fs::path& bin, const fs::path& scenario, const fs::path& work, int n,
                  const std::string& tag, bool process, int frames,
                  const std::vector<std::string>& extra) {
  const fs::path out = work / (tag + "_" + std::to_string(n));
  const int domain = 200 + static_cast<int>(getpid() % 30);
  std::vector<std::string> ch{(bin / "tacc_channel").string(),
                              "--scenario",
                              scenario.string(),
                              "--out",
                              out.string(),
                              "--nodes",
                              process ? "process" : "virtual",
                              "--frames",
                              std::to_string(frames),
                              "--quiet",
                              "--domain",
                              std::to_string(domain),
                              "--run-id",
                              "7",
                              "--discovery-timeout-s",
                              "60",
                              "--barrier-timeout-ms",
                              "30000"};
  ch.insert(ch.end(), extra.begin(), extra.end());
  const auto spawned = Clock::now();
  const pid_t channel = spawn(ch, work / (tag + "_channel.log"));
  std::vector<pid_t> agents;
  if (process)
    for (int a = 0; a < n; ++a)
      agents.push_back(spawn({(bin / "tacc_agent").string(), "--node", std::to_string(a),
                              "--scenario", scenario.string(), "--domain", std::to_string(domain),
                              "--run-id", "7", "--quiet", "--timeout-s", "60"},
                             work / (tag + "_agent_" + std::to_string(a) + ".log")));
  Row row;
  // Threads, sampled while the channel runs.
  int status = 0;
  struct rusage ru {};
  std::vector<pid_t> all{channel};
  all.insert(all.end(), agents.begin(), agents.end());
  std::vector<std::pair<double, double>> sampled;  // (s since the channel's start, switches)
  for (int poll = 0; wait4(channel, &status, WNOHANG, &ru) == 0; ++poll) {
    row.threads_channel = std::max(row.threads_channel, threads_of(channel));
    if (!agents.empty()) row.threads_agent = std::max(row.threads_agent, threads_of(agents[0]));
    if (process && poll % 5 == 0)
      sampled.emplace_back(std::chrono::duration<double>(Clock::now() - spawned).count(),
                           switches_now(all));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  row.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  row.rss_channel_mib = ru.ru_maxrss / 1024.0;
  double cpu = cpu_s(ru);
  double switches = static_cast<double>(ru.ru_nvcsw);
  double total = 0.0;
  for (pid_t p : agents) {
    int c = 0;
    total += wait_rss_mib(p, &c, &cpu, &switches);
  }
  row.rss_agent_mib = agents.empty() ? 0.0 : total / static_cast<double>(agents.size());
  const auto s = read_summary(out);
  row.frames = s.steps_run();
  row.fps = s.wall_time_s() > 0 ? s.steps_run() / s.wall_time_s() : 0.0;
  row.startup_s = s.startup_s();
  if (row.frames > 0) {
    row.cpu_ms_per_frame = 1000.0 * cpu / row.frames;
    row.switches_per_frame = switches / row.frames;
  }
  const double lo = s.startup_s() + 0.15 * s.wall_time_s();
  const double hi = s.startup_s() + 0.85 * s.wall_time_s();
  const std::pair<double, double>* first = nullptr;
  const std::pair<double, double>* last = nullptr;
  for (const auto& p : sampled)
    if (p.first >= lo && p.first <= hi) {
      if (!first) first = &p;
      last = &p;
    }
  if (first && last != first && row.fps > 0)
    row.loop_switches_per_frame =
        (last->second - first->second) / ((last->first - first->first) * row.fps);
  row.lost = s.lost_nodes_size();
  if (s.has_frame_protocol() && s.frame_protocol().frames() > 0) {
    row.round_trips_per_frame = s.frame_protocol().round_trips_per_frame();
    row.silent_share = static_cast<double>(s.frame_protocol().silent_frames()) /
                       static_cast<double>(s.frame_protocol().frames());
  }
  return row;
}

// The raw barrier: n forked processes, each with a UDP socket on 127.0.0.1; per round the
// coordinator sends each one a 4-byte datagram and waits for all n answers. Rounds per second.
Row run_raw_barrier(int n, int rounds) {
  Row row;
  auto bound_socket = [] {
    const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    return fd;
  };
  auto address_of = [](int fd) {
    sockaddr_in a{};
    socklen_t len = sizeof a;
    getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    return a;
  };
  const int hub = bound_socket();
  const sockaddr_in hub_addr = address_of(hub);
  std::vector<sockaddr_in> addrs;
  std::vector<pid_t> children;
  for (int i = 0; i < n; ++i) {
    const int fd = bound_socket();
    addrs.push_back(address_of(fd));
    const pid_t pid = fork();
    if (pid == 0) {
      uint32_t round = 0;
      while (recv(fd, &round, sizeof round, 0) == sizeof round && round != 0)
        sendto(fd, &round, sizeof round, 0, reinterpret_cast<const sockaddr*>(&hub_addr),
               sizeof hub_addr);
      _exit(0);
    }
    close(fd);
    children.push_back(pid);
  }
  row.threads_agent = 1;
  bool ok = true;
  struct rusage hub0 {};
  getrusage(RUSAGE_THREAD, &hub0);
  const auto t0 = Clock::now();
  for (uint32_t r = 1; ok && r <= static_cast<uint32_t>(rounds); ++r) {
    for (const sockaddr_in& a : addrs)
      sendto(hub, &r, sizeof r, 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
    for (int got = 0; got < n;) {
      pollfd p{hub, POLLIN, 0};
      if (poll(&p, 1, 5000) <= 0) {
        ok = false;  // a datagram lost on loopback (buffers full): the round never completes
        break;
      }
      uint32_t back = 0;
      if (recv(hub, &back, sizeof back, 0) == sizeof back && back == r) ++got;
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  struct rusage hub1 {};
  getrusage(RUSAGE_THREAD, &hub1);
  const uint32_t stop = 0;
  for (const sockaddr_in& a : addrs)
    sendto(hub, &stop, sizeof stop, 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  double total = 0.0;
  // CPU and voluntary context switches per round: the hub's over the rounds, the children's over
  // their whole life (a fork and an exit each besides the rounds).
  double cpu = cpu_s(hub1) - cpu_s(hub0);
  double switches = static_cast<double>(hub1.ru_nvcsw - hub0.ru_nvcsw);
  for (pid_t p : children) {
    int c = 0;
    total += wait_rss_mib(p, &c, &cpu, &switches);
  }
  close(hub);
  row.ok = ok;
  row.frames = rounds;
  row.fps = ok && wall > 0 ? rounds / wall : 0.0;
  row.rss_agent_mib = total / n;
  row.cpu_ms_per_frame = 1000.0 * cpu / rounds;
  row.switches_per_frame = switches / rounds;
  return row;
}

void print_row(int n, const std::string& mode, const Row& r, double raw_fps) {
  auto opt = [](double v, const char* fmt) {
    if (v < 0) return std::string("-");
    char b[32];
    std::snprintf(b, sizeof b, fmt, v);
    return std::string(b);
  };
  std::printf("%6d  %-10s %7d %9.0f %8.1f %8s %8s %8s %7s %8s %8s %8s %8s %8s %5d %8s%s\n", n,
              mode.c_str(),
              r.frames, r.fps, r.fps * kFrameS,
              raw_fps > 0 && mode != "raw" ? opt(r.fps / raw_fps, "%.3f").c_str() : "-",
              opt(r.round_trips_per_frame, "%.2f").c_str(), opt(r.silent_share, "%.2f").c_str(),
              opt(r.startup_s > 0 ? r.startup_s : -1, "%.2f").c_str(),
              opt(r.threads_agent > 0 ? r.threads_agent : -1, "%.0f").c_str(),
              opt(r.threads_channel > 0 ? r.threads_channel : -1, "%.0f").c_str(),
              opt(r.rss_agent_mib > 0 ? r.rss_agent_mib : -1, "%.1f").c_str(),
              opt(r.cpu_ms_per_frame, "%.3f").c_str(), opt(r.switches_per_frame, "%.1f").c_str(),
              r.lost, opt(r.loop_switches_per_frame, "%.1f").c_str(),
              r.ok ? "" : "  (failed)");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tacc;
  auto flags = Flags::parse(argc, argv,
                            {"agents", "virtual-frames", "process-frames", "raw-rounds", "seed",
                             "baseline-bin", "modes", "qos"});
  if (!flags) {
    std::fprintf(stderr, "tacc_bench_emulation: %s\n", flags.error().message.c_str());
    return 2;
  }
  auto vframes = flags->get_int("virtual-frames", 20000, 1, 10'000'000);
  auto pframes = flags->get_int("process-frames", 2000, 1, 10'000'000);
  auto raw_rounds = flags->get_int("raw-rounds", 5000, 1, 10'000'000);
  auto seed = flags->get_uint64("seed", 1);
  if (!vframes || !pframes || !raw_rounds || !seed) {
    std::fprintf(stderr, "tacc_bench_emulation: bad flag value\n");
    return 2;
  }
  std::vector<int> sizes;
  std::stringstream list(flags->get_or("agents", "10,30,100"));
  for (std::string item; std::getline(list, item, ',');) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (*end != '\0' || v < 2 || v > 256) {
      std::fprintf(stderr, "tacc_bench_emulation: --agents: '%s' is not in [2, 256]\n",
                   item.c_str());
      return 2;
    }
    sizes.push_back(static_cast<int>(v));
  }
  const std::string baseline = flags->get_or("baseline-bin", "");
  std::set<std::string> modes;
  std::stringstream ml(flags->get_or("modes", baseline.empty()
                                                  ? "virtual,lookahead,frame,raw"
                                                  : "virtual,lookahead,frame,baseline,raw"));
  for (std::string m; std::getline(ml, m, ',');) {
    if (m != "virtual" && m != "lookahead" && m != "frame" && m != "udp" && m != "shm" &&
        m != "baseline" && m != "raw" && m != "qos") {
      std::fprintf(stderr, "tacc_bench_emulation: --modes: unknown mode '%s'\n", m.c_str());
      return 2;
    }
    modes.insert(m);
  }
  if (modes.count("baseline") && baseline.empty()) {
    std::fprintf(stderr, "tacc_bench_emulation: --modes baseline needs --baseline-bin DIR\n");
    return 2;
  }
  const std::string qos_file = flags->get_or("qos", "");
  if ((modes.count("qos") > 0) == qos_file.empty()) {
    std::fprintf(stderr, "tacc_bench_emulation: --modes qos and --qos FILE go together\n");
    return 2;
  }
  if (!qos_file.empty() && !fs::is_regular_file(qos_file)) {
    std::fprintf(stderr, "tacc_bench_emulation: --qos: %s is not a file\n", qos_file.c_str());
    return 2;
  }

  char exe[4096] = {};
  const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
  const fs::path bin = len > 0 ? fs::path(exe).parent_path() : fs::path(".");
  const fs::path work =
      fs::temp_directory_path() / ("tacc_bench_emulation_" + std::to_string(getpid()));
  fs::create_directories(work);

  std::printf("%6s  %-10s %7s %9s %8s %8s %8s %8s %7s %8s %8s %8s %8s %8s %5s %8s\n", "nodes",
              "mode", "frames", "frames/s", "x real", "/ raw", "rt/frame", "silent", "start s",
              "thr/agt", "thr/chan", "MiB/agt", "cpu ms/f", "csw/f", "lost", "csw/f lp");
  for (int n : sizes) {
    agent::GeneratorOptions g;
    g.num_agents = n;
    g.num_tasks = 2 * n;
    g.side_m = 4000.0 * std::sqrt(n / 10.0);
    g.seed = *seed;
    g.episode_frames = static_cast<int>(std::max(*vframes, *pframes));
    auto proto = agent::generate_scenario(g);
    const fs::path scenario = work / ("scenario_" + std::to_string(n) + ".json");
    std::ofstream(scenario) << to_json_file_text(proto);

    // The raw barrier first: every other row is quoted against it.
    Row raw;
    if (modes.count("raw")) raw = run_raw_barrier(n, static_cast<int>(*raw_rounds));
    const int pf = static_cast<int>(*pframes);
    if (modes.count("virtual"))
      print_row(
          n, "virtual",
          run_emulation(bin, scenario, work, n, "virtual", false, static_cast<int>(*vframes), {}),
          raw.fps);
    if (modes.count("lookahead"))
      print_row(n, "lookahead",
                run_emulation(bin, scenario, work, n, "lookahead", true, pf, {"--lookahead", "on"}),
                raw.fps);
    if (modes.count("frame"))
      print_row(n, "frame",
                run_emulation(bin, scenario, work, n, "frame", true, pf, {"--lookahead", "off"}),
                raw.fps);
    for (const char* transport : {"udp", "shm"}) {
      if (!modes.count(transport)) continue;
      setenv("TACC_DDS_TRANSPORT", transport, 1);  // the processes spawned inherit it
      print_row(n, transport,
                run_emulation(bin, scenario, work, n, transport, true, pf, {"--lookahead", "on"}),
                raw.fps);
      unsetenv("TACC_DDS_TRANSPORT");
    }
    if (modes.count("qos")) {
      const char* before = std::getenv("TACC_DDS_QOS");
      const std::string kept = before ? before : "";
      setenv("TACC_DDS_QOS", qos_file.c_str(), 1);  // the processes spawned inherit it
      print_row(n, "qos",
                run_emulation(bin, scenario, work, n, "qos", true, pf, {"--lookahead", "on"}),
                raw.fps);
      if (before)
        setenv("TACC_DDS_QOS", kept.c_str(), 1);
      else
        unsetenv("TACC_DDS_QOS");
    }
    if (modes.count("baseline"))
      print_row(n, "baseline", run_emulation(baseline, scenario, work, n, "baseline", true, pf, {}),
                raw.fps);
    if (modes.count("raw")) print_row(n, "raw", raw, raw.fps);
  }
  fs::remove_all(work);
  std::printf(
      "frames/s: process modes over the episode's frames (summary wall_time_s); raw: barrier "
      "rounds/s.\n/ raw: frames/s over the raw barrier's rounds/s with as many processes. "
      "rt/frame: barrier round trips per frame\n(summary frame_protocol); silent: share of frames "
      "without any DDS sample. thr/agt, thr/chan: most threads\nseen in agent 0 and the channel "
      "while running. MiB/agt: mean peak RSS of one agent process. cpu ms/f: CPU time (user + system)\nof the channel and all agents over the run, start-up included, per frame; csw/f: their voluntary\ncontext switches per frame (threads put to sleep and woken again); csw/f lp: the same in the middle\n70%% of the frame loop only (every thread's /proc status, sampled every 250 ms). qos: lookahead\nwith --qos FILE as the endpoint QoS file (TACC_DDS_QOS). raw: cpu ms/f and csw/f per round (one\nround trip to each process), the hub's thread over the rounds and the children's whole life.\n");
  return 0;
}
