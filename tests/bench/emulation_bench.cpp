// tacc_bench_emulation: emulated frames per second, speed-up over real time (22.08 ms per frame)
// and memory per node, for swarms of 10, 30 and 100 nodes, as agent processes over DDS and as
// virtual nodes inside the channel. Random scenarios with twice as many tasks as agents. A
// benchmark, not a test: it prints figures and asserts nothing.
//   tacc_bench_emulation [--agents 10,30,100] [--virtual-frames N] [--process-frames N] [--seed S]
#include <fcntl.h>
#include <google/protobuf/util/json_util.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "agent/common/cli_flags.hpp"
#include "agent/common/json_output.hpp"
#include "agent/scenario/scenario_generator.hpp"
#include "idl/run_summary.pb.h"

namespace {

namespace fs = std::filesystem;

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

// Waits for pid; returns its peak RSS in MiB (or -1 on failure).
double wait_rss_mib(pid_t pid, int* code) {
  int status = 0;
  struct rusage ru {};
  wait4(pid, &status, 0, &ru);
  *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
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

}  // namespace

int main(int argc, char** argv) {
  using namespace tacc;
  auto flags = Flags::parse(argc, argv, {"agents", "virtual-frames", "process-frames", "seed"});
  if (!flags) {
    std::fprintf(stderr, "tacc_bench_emulation: %s\n", flags.error().message.c_str());
    return 2;
  }
  auto vframes = flags->get_int("virtual-frames", 20000, 1, 10'000'000);
  auto pframes = flags->get_int("process-frames", 2000, 1, 10'000'000);
  auto seed = flags->get_uint64("seed", 1);
  if (!vframes || !pframes || !seed) return 2;
  std::vector<int> sizes;
  std::stringstream list(flags->get_or("agents", "10,30,100"));
  for (std::string item; std::getline(list, item, ',');) sizes.push_back(std::stoi(item));

  char exe[4096] = {};
  const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
  const fs::path bin = len > 0 ? fs::path(exe).parent_path() : fs::path(".");
  const fs::path work =
      fs::temp_directory_path() / ("tacc_bench_emulation_" + std::to_string(getpid()));
  fs::create_directories(work);
  const double frame_s = 0.02208;

  std::printf("%-8s %6s %8s %12s %10s %14s %14s %10s %6s\n", "nodes", "agents", "frames",
              "frames/s", "x realtime", "RSS total MiB", "MiB per node", "t* frames", "lost");

  for (int n : sizes) {
    agent::GeneratorOptions g;
    g.num_agents = n;
    g.num_tasks = 2 * n;
    g.side_m = 4000.0 * std::sqrt(n / 10.0);
    g.seed = *seed;
    g.episode_frames = static_cast<int>(*vframes);
    auto proto = agent::generate_scenario(g);
    const fs::path scenario = work / ("scenario_" + std::to_string(n) + ".json");
    std::ofstream(scenario) << to_json_file_text(proto);

    for (const char* mode : {"virtual", "process"}) {
      const bool virt = std::string(mode) == "virtual";
      const int frames = static_cast<int>(virt ? *vframes : *pframes);
      const fs::path out = work / (std::string(mode) + "_" + std::to_string(n));
      const int domain = 200 + static_cast<int>(getpid() % 30);
      std::vector<std::string> ch{(bin / "tacc_channel").string(),
                                  "--scenario",
                                  scenario.string(),
                                  "--out",
                                  out.string(),
                                  "--nodes",
                                  mode,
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
      const pid_t channel = spawn(ch, work / (std::string(mode) + "_channel.log"));
      std::vector<pid_t> agents;
      if (!virt)
        for (int a = 0; a < n; ++a)
          agents.push_back(
              spawn({(bin / "tacc_agent").string(), "--node", std::to_string(a), "--scenario",
                     scenario.string(), "--domain", std::to_string(domain), "--run-id", "7",
                     "--quiet", "--timeout-s", "60"},
                    work / ("agent_" + std::to_string(a) + ".log")));
      int code = 0;
      double total = wait_rss_mib(channel, &code);
      const double channel_rss = total;
      for (pid_t p : agents) {
        int c = 0;
        total += wait_rss_mib(p, &c);
      }
      const auto s = read_summary(out);
      const double wall = s.wall_time_s();
      const double fps = wall > 0 ? s.steps_run() / wall : 0.0;
      const double per_node = virt ? channel_rss / n : (total - channel_rss) / n;
      std::printf("%-8s %6d %8d %12.0f %10.1f %14.1f %14.2f %10d %6d%s\n", mode, n, s.steps_run(),
                  fps, fps * frame_s, total, per_node, s.convergence_step(), s.lost_nodes_size(),
                  code == 0 ? "" : "  (channel failed)");
      std::fflush(stdout);
    }
  }
  fs::remove_all(work);
  std::printf(
      "MiB per node: virtual = channel peak RSS / nodes (includes the channel itself); "
      "process = mean peak RSS of one tacc_agent.\n");
  return 0;
}
