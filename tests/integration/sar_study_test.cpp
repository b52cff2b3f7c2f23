// tacc_sar end to end: agent processes on the realtime clock per budget, the table and pictures.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <string>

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

}  // namespace
