// tacc_bench_startup: how reliably and how fast tacc_launch, with its defaults, starts swarms of
// agent processes. For each size (scenarios like swarm_30uav with N UAVs and 2N tasks) it runs
// `tries` launches of a short episode one after the other and prints each try (exit code, nodes
// that never connected or were lost, summary.json's startup_s and connected_s, the launch's wall
// time), then per size how many tries started fully (exit 0, every node connected, none lost) and
// the start-up times (min / median / max). A benchmark, not a test: it asserts nothing.
//   tacc_bench_startup [--agents 30,100,200] [--tries 10] [--frames 20]
// Environment variables reach the launches (TACC_DDS_DISCOVERY=simple compares with Fast DDS's
// simple discovery).
#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "agent/common/cli_flags.hpp"
#include "idl/run_summary.pb.h"
#include "launch/process/process_runner.hpp"
#include "tests/integration/big_swarm.hpp"

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace {

namespace fs = std::filesystem;

tacc::idl::RunSummary read_summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  std::stringstream s;
  s << in.rdbuf();
  tacc::idl::RunSummary out;
  (void)google::protobuf::util::JsonStringToMessage(s.str(), &out);
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tacc;
  auto flags = Flags::parse(argc, argv, {"agents", "tries", "frames"});
  if (!flags) {
    std::fprintf(stderr, "tacc_bench_startup: %s\n", flags.error().message.c_str());
    return 2;
  }
  auto tries = flags->get_int("tries", 10, 1, 1000);
  auto frames = flags->get_int("frames", 20, 1, 100000);
  if (!tries || !frames) {
    std::fprintf(stderr, "tacc_bench_startup: %s\n",
                 (!tries ? tries.error() : frames.error()).message.c_str());
    return 2;
  }
  std::vector<int> sizes;
  std::stringstream list(flags->get_or("agents", "30,100,200"));
  for (std::string item; std::getline(list, item, ',');) sizes.push_back(std::stoi(item));

  char exe[4096] = {};
  const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
  const fs::path bin = len > 0 ? fs::path(exe).parent_path() : fs::path(".");
  const fs::path work =
      fs::temp_directory_path() / ("tacc_bench_startup_" + std::to_string(getpid()));
  fs::create_directories(work);

  struct Row {
    int agents = 0, full = 0;
    std::vector<double> startup, wall;
  };
  std::vector<Row> rows;
  std::printf("%6s %4s %5s %10s %6s %10s %12s %7s\n", "agents", "try", "exit", "never_conn", "lost",
              "startup_s", "connected_s", "wall_s");
  for (int n : sizes) {
    auto scenario = testing::write_big_swarm(TACC_SOURCE_DIR, n, 2 * n,
                                             work / ("swarm_" + std::to_string(n) + ".json"));
    if (!scenario) {
      std::fprintf(stderr, "tacc_bench_startup: %s\n", scenario.error().message.c_str());
      return 1;
    }
    Row row;
    row.agents = n;
    for (int t = 1; t <= *tries; ++t) {
      const fs::path out = work / ("run_" + std::to_string(n) + "_" + std::to_string(t));
      launch::ProcessOptions o;
      o.merge_stderr = true;
      o.stdout_file = out.string() + ".log";
      o.timeout = std::chrono::minutes(5);
      const auto t0 = std::chrono::steady_clock::now();
      auto r = launch::run_process(
          {(bin / "tacc_launch").string(), "--scenario", scenario->string(), "--out", out.string(),
           "--frames", std::to_string(*frames), "--quiet"},
          o);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const int code = r ? r->exit_code() : -1;
      const auto s = read_summary(out);
      const bool full = code == 0 && s.nodes_size() == n && s.never_connected_size() == 0 &&
                        s.lost_nodes_size() == 0;
      row.full += full;
      if (s.startup_s() > 0) row.startup.push_back(s.startup_s());
      row.wall.push_back(wall);
      std::printf("%6d %4d %5d %10d %6d %10.2f %12.2f %7.2f%s\n", n, t, code,
                  s.never_connected_size(), s.lost_nodes_size(), s.startup_s(),
                  s.startup().connected_s(), wall, full ? "" : "  (did not start fully)");
      if (!full) {  // what went wrong, from the launcher's output (kept with the run directory)
        std::ifstream log(out.string() + ".log");
        for (std::string line; std::getline(log, line);)
          if (line.rfind("tacc_", 0) == 0 && line.find(": ") != std::string::npos &&
              line.find("tacc_channel:   ") == std::string::npos)
            std::printf("         %s\n", line.c_str());
        std::printf("         kept: %s\n", out.c_str());
      }
      std::fflush(stdout);
      if (full) {
        fs::remove_all(out);
        fs::remove(out.string() + ".log");
      }
    }
    rows.push_back(row);
  }
  std::printf("\n%6s %14s %12s %12s %12s %14s\n", "agents", "started fully", "startup min",
              "startup med", "startup max", "wall med (s)");
  for (const Row& r : rows) {
    const auto [lo, hi] = std::minmax_element(r.startup.begin(), r.startup.end());
    std::printf("%6d %9d of %2zu %12.2f %12.2f %12.2f %14.2f\n", r.agents, r.full, r.wall.size(),
                r.startup.empty() ? 0.0 : *lo, median(r.startup), r.startup.empty() ? 0.0 : *hi,
                median(r.wall));
  }
  bool kept = false;
  for (const auto& e : fs::directory_iterator(work)) kept = kept || e.is_directory();
  if (!kept) fs::remove_all(work);
  return 0;
}
