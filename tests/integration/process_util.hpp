// Helpers for tests that start the project's executables as real processes.
#pragma once

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "idl/run_summary.pb.h"
#include "launch/process/dds_shm.hpp"
#include "launch/process/process_runner.hpp"

namespace tacc::testing {

// Where the executables are, and the shipped SAR scenario most integration tests run.
inline const std::string kBin = TACC_BIN_DIR;
inline const std::string kSar =
    std::string(TACC_SOURCE_DIR) + "/launch/scenarios/sar_10uav_20tasks.json";

struct ProcessRun {
  int exit_code;       // -1: killed by a signal, or not started
  std::string output;  // stdout and stderr
};

// The integration tests' ctest TIMEOUT: a command that takes longer fails its test anyway. The
// runner kills it (and its process group) rather than leaving it behind.
inline constexpr std::chrono::seconds kCommandTimeout(120);

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A CSV file's text without its comment lines (those starting with '#': training.csv's
// provenance), and its remaining lines.
inline std::string without_comments(const std::string& text) {
  std::stringstream in(text);
  std::string out;
  for (std::string line; std::getline(in, line);)
    if (line.rfind('#', 0) != 0) out += line + "\n";
  return out;
}
inline std::vector<std::string> csv_lines(const std::string& text) {
  std::stringstream in(without_comments(text));
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// Runs `argv` (no shell: argv[0] a path or a name in PATH) to completion, stdout and stderr into
// one stream in the order written (as 2>&1), captured, or written to `log` and then read back.
inline ProcessRun run_command(const std::vector<std::string>& argv,
                              const std::filesystem::path& log = {}) {
  tacc::launch::ProcessOptions o;
  o.merge_stderr = true;
  o.stdout_file = log;
  o.timeout = kCommandTimeout;
  auto r = tacc::launch::run_process(argv, o);
  if (!r) return {-1, r.error().message};
  std::string output = log.empty() ? r->out : read_file(log);
  if (r->timed_out) output += "\n[" + argv[0] + ": " + r->describe() + "]\n";
  return {r->exit_code(), output};
}

// `base` followed by `more`: a command line built from a common part.
inline std::vector<std::string> with(std::vector<std::string> base,
                                     const std::vector<std::string>& more) {
  base.insert(base.end(), more.begin(), more.end());
  return base;
}

// The arguments joined by spaces, for messages.
inline std::string command_line(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& a : argv) out += (out.empty() ? "" : " ") + a;
  return out;
}

// The pids tacc_launch recorded in DIR/logs/pids.txt ("agent 3 12345"), in the order started:
// the channel first, then the agents (not ascending: pids wrap around).
inline std::vector<pid_t> launched_pids(const std::filesystem::path& out) {
  std::vector<pid_t> pids;
  std::ifstream in(out / "logs" / "pids.txt");
  std::string line;
  while (std::getline(in, line)) {
    const auto sp = line.rfind(' ');
    if (sp != std::string::npos) pids.push_back(static_cast<pid_t>(std::stol(line.substr(sp + 1))));
  }
  return pids;
}

// DIR/summary.json as written by tacc_channel/tacc_launch (a failed parse fails the test).
inline idl::RunSummary summary_of(const std::filesystem::path& dir) {
  idl::RunSummary s;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(read_file(dir / "summary.json"), &s).ok())
      << dir;
  return s;
}

inline bool alive(pid_t pid) { return kill(pid, 0) == 0; }

// Live processes whose command line (arguments joined by spaces) contains every one of `parts`
// (read from /proc: no procps needed, which a minimal Debian does not have). Zombies have an empty
// command line and never match.
// With `env` not empty, only those whose environment holds that entry ("NAME=value"): how a run's
// processes are told their domain and run id (agent/dds/security.hpp), which are not on their
// command lines.
inline std::vector<pid_t> processes_with(const std::vector<std::string>& parts,
                                         const std::string& env = {}) {
  std::vector<pid_t> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "cmdline", std::ios::binary);
    std::string cmd((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (char& c : cmd)
      if (c == '\0') c = ' ';
    bool all = !cmd.empty();
    for (const auto& p : parts) all = all && cmd.find(p) != std::string::npos;
    if (all && !env.empty()) {
      std::ifstream ein(e.path() / "environ", std::ios::binary);
      std::string entries((std::istreambuf_iterator<char>(ein)), std::istreambuf_iterator<char>());
      const std::string nul(1, '\0');
      all = (nul + entries).find(nul + env + nul) != std::string::npos;
    }
    if (all) out.push_back(static_cast<pid_t>(std::stol(name)));
  }
  return out;
}

// Fast DDS files in /dev/shm that no live process uses (launch/process/dds_shm.hpp): what a
// killed process left there and no one removed. Files of runs in progress (concurrent tests')
// are in use and not listed.
inline std::set<std::string> dds_shm_entries() { return launch::dead_dds_files(); }

// Every Fast DDS file in /dev/shm, alive or dead: what a test takes at its start as `before`. A
// file already there is not the test's leftover, even if it looked alive then: a stale file of an
// earlier killed run reads as in use while a concurrent participant checks it (Fast DDS's zombie
// test locks it for a moment) or maps a port file of the same number, and compared with the dead
// files alone it was counted as this test's (seen: a segment of 07:02 "left" by a test at 12:13).
inline std::set<std::string> dds_shm_snapshot() { return launch::dds_shm_files(); }

// The entries of dds_shm_entries() that were not in `before` (dds_shm_snapshot()) and are still
// there once each run that may remove them has ended: a concurrent test's launcher removes what
// its own killed processes left when its run ends, so an entry is waited for (up to 60 s) before
// it counts.
inline std::set<std::string> dds_shm_left(const std::set<std::string>& before) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (true) {
    std::set<std::string> left;
    for (const auto& e : dds_shm_entries())
      if (!before.count(e)) left.insert(e);
    if (left.empty() || std::chrono::steady_clock::now() > end) return left;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

// Starts `argv` (a tacc_launch command line whose run directory is `out`) in the background, its
// output to OUT.log; returns it once each of the scenario's `agents` agents has started its
// episode (their logs in OUT/logs say so), or after 30 s.
inline Result<launch::Process> start_when_agents_started(const std::vector<std::string>& argv,
                                                          const std::filesystem::path& out,
                                                          int agents) {
  std::filesystem::create_directories(out);
  launch::ProcessOptions o;
  o.merge_stderr = true;
  o.stdout_file = out.string() + ".log";
  o.timeout = kCommandTimeout;
  auto launcher = launch::Process::start(argv, o);
  if (!launcher) return launcher;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    int started = 0;
    for (int a = 0; a < agents; ++a)
      started += read_file(out / "logs" / ("agent_" + std::to_string(a) + ".log"))
                     .find("started") != std::string::npos;
    if (started == agents) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return launcher;
}

}  // namespace tacc::testing
