// tacc_bench_security: what DDS Security costs an emulation run: frames per second of the frame
// loop (summary.json's steps_run / wall_time_s), start-up (startup_s) and the whole launch
// (wall clock of tacc_launch, the run's CA and certificates included), with --security off and
// on, for the shipped 10-agent and 30-agent scenarios, every agent a process. Interleaved: each
// pair runs off and on back to back, alternating which goes first, so the ratio is side by side
// on a shared machine. Prints the load average before and after. A benchmark, not a test: it
// prints figures and asserts nothing.
//   tacc_bench_security [--pairs N] [--frames N] [--seed S]
#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "agent/common/cli_flags.hpp"
#include "idl/run_summary.pb.h"
#include "launch/process/process_runner.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string loadavg() {
  std::string s = read_file("/proc/loadavg");
  return s.substr(0, s.find(' ', s.find(' ', s.find(' ') + 1) + 1));
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Sample {
  double fps = 0, startup_s = 0, launch_s = 0;
  bool ok = false;
};

Sample run_once(const std::string& bin, const std::string& scenario, const std::string& security,
                int frames, uint64_t seed, const fs::path& out) {
  fs::remove_all(out);
  tacc::launch::ProcessOptions o;
  o.merge_stderr = true;
  o.timeout = std::chrono::seconds(600);
  const auto t0 = Clock::now();
  auto r = tacc::launch::run_process(
      {bin + "/tacc_launch", "--scenario", scenario, "--out", out.string(), "--frames",
       std::to_string(frames), "--seed", std::to_string(seed), "--security", security, "--quiet"},
      o);
  Sample s;
  s.launch_s = std::chrono::duration<double>(Clock::now() - t0).count();
  tacc::idl::RunSummary summary;
  if (!r || r->exit_code() != 0 ||
      !google::protobuf::util::JsonStringToMessage(read_file(out / "summary.json"), &summary)
           .ok()) {
    std::fprintf(stderr, "tacc_bench_security: %s --security %s failed: %s\n", scenario.c_str(),
                 security.c_str(), r ? r->out.c_str() : r.error().message.c_str());
    return s;
  }
  s.fps = summary.steps_run() / std::max(summary.wall_time_s(), 1e-9);
  s.startup_s = summary.startup_s();
  s.ok = true;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const tacc::ToolFlags tool{
      "tacc_bench_security",
      "Frames per second, start-up and launch time with DDS Security off and on, 10 and 30 agent "
      "processes, interleaved.",
      {tacc::flag_value("pairs", "N", "off/on pairs per scenario", "5"),
       tacc::flag_value("frames", "N", "frames per run", "500"),
       tacc::flag_value("seed", "S", "the runs' seed", "1")},
      ""};
  auto flags = tacc::Flags::parse(argc, argv, tool);
  if (!flags) {
    std::fprintf(stderr, "%s\n", flags.error().message.c_str());
    return 2;
  }
  if (flags->help_requested()) {
    std::printf("%s", tool.help().c_str());
    return 0;
  }
  const int pairs = static_cast<int>(*flags->get_int("pairs", 5, 1, 100));
  const int frames = static_cast<int>(*flags->get_int("frames", 500, 1, 100000));
  const uint64_t seed = *flags->get_uint64("seed", 1);
  const std::string bin = TACC_BIN_DIR;
  const std::string scenarios = std::string(TACC_SOURCE_DIR) + "/launch/scenarios/";
  const std::vector<std::pair<std::string, int>> cases{{"sar_10uav_20tasks.json", 10},
                                                       {"swarm_30uav.json", 30}};
  const fs::path root =
      fs::temp_directory_path() / ("tacc_bench_security_" + std::to_string(getpid()));
  std::printf("load average before: %s\n", loadavg().c_str());
  std::map<std::pair<int, std::string>, std::vector<Sample>> all;
  for (int p = 0; p < pairs; ++p)
    for (const auto& [file, n] : cases) {
      const std::vector<std::string> order =
          p % 2 ? std::vector<std::string>{"on", "off"} : std::vector<std::string>{"off", "on"};
      for (const std::string& sec : order) {
        Sample s = run_once(bin, scenarios + file, sec, frames, seed, root / (sec + file));
        std::printf(
            "pair %d, %d processes, security %-3s: %.1f frames/s, start-up %.2f s, "
            "launch %.2f s\n",
            p + 1, n, sec.c_str(), s.fps, s.startup_s, s.launch_s);
        std::fflush(stdout);
        if (s.ok) all[{n, sec}].push_back(s);
      }
    }
  std::printf("load average after: %s\n\n", loadavg().c_str());
  std::printf(
      "| processes | security | runs | frames/s (median) | start-up s (median) | launch s "
      "(median) |\n|---|---|---|---|---|---|\n");
  for (const auto& [key, v] : all) {
    std::vector<double> fps, st, ls;
    for (const Sample& s : v) {
      fps.push_back(s.fps);
      st.push_back(s.startup_s);
      ls.push_back(s.launch_s);
    }
    std::printf("| %d | %s | %zu | %.1f | %.2f | %.2f |\n", key.first, key.second.c_str(), v.size(),
                median(fps), median(st), median(ls));
  }
  // The ratio per pair, on / off, side by side.
  for (const auto& [file, n] : cases) {
    const auto& off = all[{n, "off"}];
    const auto& on = all[{n, "on"}];
    std::vector<double> ratios;
    for (size_t i = 0; i < std::min(off.size(), on.size()); ++i)
      ratios.push_back(on[i].fps / off[i].fps);
    std::printf("%d processes: frames/s secured / unsecured, median of %zu pairs: %.3f\n", n,
                ratios.size(), median(ratios));
  }
  std::error_code ec;
  fs::remove_all(root, ec);
  return 0;
}
