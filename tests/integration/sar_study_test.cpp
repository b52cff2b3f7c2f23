// tacc_sar end to end: agent processes on the realtime clock per budget, the table and pictures.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>

#include "process_util.hpp"

namespace {

namespace fs = std::filesystem;
using tacc::testing::read_file;
using tacc::testing::run_command;

TEST(SarStudy, EachBudgetAndGateIsRunAndReportedWithItsPictures) {
  const fs::path dir = fs::temp_directory_path() / ("tacc_sar_test_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const std::string bin = tacc::testing::kBin;
  const std::string sar = tacc::testing::kSar;
  auto t = run_command({bin + "/tacc_trainer", "--quiet", "--iterations", "1",
                        "--episodes-per-iteration", "1", "--scenario", sar, "--out",
                        (dir / "policy").string()});
  ASSERT_EQ(t.exit_code, 0) << t.output;
  auto r = run_command({bin + "/tacc_sar", "--quiet", "--budgets", "0.3,0.6", "--scenario", sar,
                        "--policy", (dir / "policy" / "policy.pb").string(), "--out",
                        (dir / "sar").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::stringstream csv(read_file(dir / "sar" / "sar.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("budget_s,gate,frames,conflict_free,path_conflict_points,unassigned,", 0),
            0u);
  std::vector<std::string> runs;
  while (std::getline(csv, line)) {
    std::stringstream f(line);
    std::string budget, gate, frames;
    std::getline(f, budget, ',');
    std::getline(f, gate, ',');
    std::getline(f, frames, ',');
    runs.push_back(budget + " " + gate + " " + frames);
  }
  // 0.3 s and 0.6 s of 22.08 ms frames.
  EXPECT_EQ(runs, (std::vector<std::string>{"0.3 acbba 13", "0.3 tacc 13", "0.6 acbba 27",
                                            "0.6 tacc 27"}));
  for (const char* run : {"acbba_0.3s", "tacc_0.3s", "acbba_0.6s", "tacc_0.6s"}) {
    EXPECT_TRUE(fs::exists(dir / "sar" / run / "summary.json")) << run;
    EXPECT_NE(read_file(dir / "sar" / run / "summary.json").find("\"clock\": \"realtime\""),
              std::string::npos)
        << run;
  }
  {  // gnuplot-nox is a bootstrap package: the pictures must be there
    for (const char* png :
         {"paths_0.3s.png", "schedule_0.3s.png", "paths_0.6s.png", "schedule_0.6s.png"})
      EXPECT_GT(fs::file_size(dir / "sar" / png), 1000u) << png;
  }
  auto bad =
      run_command({bin + "/tacc_sar", "--budgets", "0.5,-1", "--scenario", sar, "--policy",
                   (dir / "policy" / "policy.pb").string(), "--out", (dir / "bad").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("got '-1'"), std::string::npos) << bad.output;
  fs::remove_all(dir);
}

// Waits until every agent of the tacc_launch run in `dir` has started; its pids (channel, agents).
std::vector<pid_t> wait_for_run(const fs::path& dir) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    int started = 0;
    for (int a = 0; a < 10; ++a)
      started +=
          read_file(dir / "logs" / ("agent_" + std::to_string(a) + ".log")).find("started") !=
          std::string::npos;
    const auto pids = tacc::testing::launched_pids(dir);
    if (started == 10 && pids.size() == 11) return pids;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return {};
}

// Issue 11: "tacc_sar --seed 2 --budgets 0.5 once showed TACC 'not conflict-free, 7 unassigned':
// the run lagged 1.3 s behind a 0.5 s budget with 194 missing uplinks; sar.md shows none of it",
// and "tacc_sar --budgets 100: every agent died, row says 'conflict-free: yes'". Here the ACBBA
// run's channel is starved of the CPU for 0.6 s and every agent of the TACC run is killed.
TEST(SarStudy, RunsThatAreNotResultsSaySoInTheTablesAndTheStudyExits1) {
  const fs::path dir =
      fs::temp_directory_path() / ("tacc_sar_failed_test_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const std::string bin = tacc::testing::kBin;
  const std::string policy = std::string(TACC_SOURCE_DIR) + "/launch/policies/sar_10uav_20tasks.pb";
  std::thread saboteur([&] {
    const auto acbba = wait_for_run(dir / "sar" / "acbba_3s");
    if (acbba.empty()) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    kill(acbba[0], SIGSTOP);  // the channel: a machine too loaded to run it
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    kill(acbba[0], SIGCONT);
    const auto tacc = wait_for_run(dir / "sar" / "tacc_3s");
    if (tacc.empty()) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    for (size_t i = 1; i < tacc.size(); ++i) kill(tacc[i], SIGKILL);  // every agent dies
  });
  auto r = run_command({bin + "/tacc_sar", "--budgets", "3", "--scenario", tacc::testing::kSar,
                        "--policy", policy, "--out", (dir / "sar").string()});
  saboteur.join();
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("2 of 2 runs failed and are not results (see sar.md)"), std::string::npos)
      << r.output;
  const std::string md = read_file(dir / "sar" / "sar.md");
  EXPECT_NE(md.find("| 3 s | acbba | 135 | - | - | - | - | - | - | NOT A RESULT: the realtime "
                    "clock fell "),
            std::string::npos)
      << md;
  // Killed agents are lost if they had connected, never connected if the kill came first (a loaded
  // machine starts them late): either way the row says so and names all ten (after the lag, if the
  // machine was also too loaded to keep the clock).
  const std::string tacc_row = "| 3 s | tacc | 135 | - | - | - | - | - | - | NOT A RESULT: ";
  const size_t row = md.find(tacc_row);
  ASSERT_NE(row, std::string::npos) << md;
  const std::string row_text = md.substr(row, md.find('\n', row) - row);
  EXPECT_TRUE(row_text.find("every node was lost (10 of 10)") != std::string::npos ||
              row_text.find("no node ever connected (10 of 10)") != std::string::npos)
      << row_text;
  EXPECT_NE(md.find("\nMade by tacc_sar "), std::string::npos) << md;
  EXPECT_NE(r.output.find(md), std::string::npos) << r.output;  // printed as well
  const std::string csv = read_file(dir / "sar" / "sar.csv");
  EXPECT_NE(csv.find(",lost_nodes,valid,failed,invalid_reasons\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",0,1,\"the realtime clock fell "), std::string::npos) << csv;
  const size_t csv_row = csv.find("\n3,tacc,135,");
  ASSERT_NE(csv_row, std::string::npos) << csv;
  const std::string csv_text = csv.substr(csv_row + 1, csv.find('\n', csv_row + 1) - csv_row - 1);
  EXPECT_NE(csv_text.find(",10,0,1,\""), std::string::npos) << csv_text;
  EXPECT_TRUE(csv_text.find("every node was lost (10 of 10)") != std::string::npos ||
              csv_text.find("no node ever connected (10 of 10)") != std::string::npos)
      << csv_text;
  // Each run's summary says who launched it.
  EXPECT_NE(read_file(dir / "sar" / "tacc_3s" / "summary.json").find("\"launched_by\": [\n"),
            std::string::npos);
  for (pid_t pid : tacc::testing::launched_pids(dir / "sar" / "acbba_3s"))
    EXPECT_FALSE(tacc::testing::alive(pid)) << pid;
  for (pid_t pid : tacc::testing::launched_pids(dir / "sar" / "tacc_3s"))
    EXPECT_FALSE(tacc::testing::alive(pid)) << pid;
  fs::remove_all(dir);
}

}  // namespace
