#include "launch/experiments/comparison_writer.hpp"

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "launch/process/process_runner.hpp"

namespace tacc::launch {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void set(idl::Estimate* e, double mean, double ci95, double change) {
  e->set_mean(mean);
  e->set_ci95(ci95);
  e->set_change_vs_acbba_pct(change);
}

class ComparisonWriter : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tacc_comparison_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    setup_ = {"sar", 3, 2, 1, "1-3", "conflicts"};
    ComparisonRow acbba;
    acbba.name = "acbba";
    set(acbba.eval.mutable_mean_conflict_ratio(), 0.25, 0.05, 0);
    set(acbba.eval.mutable_conflict_ratio(), 0.1, 0, 0);
    set(acbba.eval.mutable_overhead_bytes_per_frame(), 400, 20.4, 0);
    set(acbba.eval.mutable_convergence_frames(), 50, 4.3, 0);
    set(acbba.eval.mutable_convergence_ms(), 1104, 93.84, 0);
    acbba.eval.set_converged_episodes(3);
    acbba.eval.set_episodes(4);
    ComparisonRow event = acbba;
    event.name = "event";
    // An ACBBA mean of 0 (tacc_eval leaves the change unset): no change is defined.
    event.eval.mutable_mean_conflict_ratio()->clear_change_vs_acbba_pct();
    ComparisonRow mocpo;
    mocpo.name = "mocpo";
    mocpo.method = &all_methods()[0];
    mocpo.train_s = 12.34;
    set(mocpo.eval.mutable_mean_conflict_ratio(), 0.2, 0.01, -20);
    set(mocpo.eval.mutable_overhead_bytes_per_frame(), 80, 5, -80);
    set(mocpo.eval.mutable_convergence_frames(), 10, 1, -80);
    set(mocpo.eval.mutable_convergence_ms(), 220.8, 22.08, -80);
    mocpo.eval.set_converged_episodes(4);
    mocpo.eval.set_episodes(4);
    rows_ = {acbba, event, mocpo};
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  ComparisonSetup setup_;
  std::vector<ComparisonRow> rows_;
};

TEST_F(ComparisonWriter, CsvHasEveryFigureAtItsPrecision) {
  write_comparison(dir_, setup_, rows_);
  std::stringstream csv(read(dir_ / "comparison.csv"));
  std::string header, acbba, event, mocpo, extra;
  std::getline(csv, header);
  std::getline(csv, acbba);
  std::getline(csv, event);
  std::getline(csv, mocpo);
  EXPECT_FALSE(std::getline(csv, extra));
  EXPECT_EQ(header,
            "method,conflict_ratio_mean,conflict_ratio_ci95,conflict_ratio_vs_acbba_pct,"
            "conflict_ratio_end,overhead_bytes_per_frame,overhead_ci95,overhead_vs_acbba_pct,"
            "convergence_frames,convergence_frames_ci95,convergence_ms,convergence_ms_ci95,"
            "convergence_vs_acbba_pct,converged_episodes,episodes,train_s,paper_conflicts_pct,"
            "paper_overhead_pct,paper_convergence_pct");
  EXPECT_EQ(acbba,
            "acbba,0.250000,0.050000,0.00,0.100000,400.00,20.40,0.00,50.00,4.30,1104.0,"
            "93.8,0.00,3,4,,,,");
  EXPECT_EQ(event,
            "event,0.250000,0.050000,,0.100000,400.00,20.40,0.00,50.00,4.30,1104.0,93.8,0.00,3,4,"
            ",,,");
  EXPECT_EQ(mocpo,
            "mocpo,0.200000,0.010000,-20.00,0.000000,80.00,5.00,-80.00,10.00,1.00,220.8,"
            "22.1,-80.00,4,4,12.3,-28.13,-81.44,-84.61");
}

TEST_F(ComparisonWriter, MarkdownShowsMeansIntervalsChangesAndThePapersFigures) {
  write_comparison(dir_, setup_, rows_);
  const std::string md = read(dir_ / "comparison.md");
  EXPECT_EQ(md.substr(0, md.find('\n')),
            "# sar: 3 iterations x 2 episodes per method (seed 1, reward conflicts), evaluated on "
            "seeds 1-3");
  EXPECT_NE(md.find("| acbba | 0.2500 +- 0.0500 (+0.0%) | 400 +- 20 (+0.0%) | 50.0 +- 4.3 (+0.0%) "
                    "| 1104 +- 94 | 3/4 | (reference) |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| event | 0.2500 +- 0.0500 (-) | 400 +- 20 (+0.0%) | 50.0 +- 4.3 (+0.0%) "
                    "| 1104 +- 94 | 3/4 |  |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| mocpo | 0.2000 +- 0.0100 (-20.0%) | 80 +- 5 (-80.0%) | 10.0 +- 1.0 "
                    "(-80.0%) | 221 +- 22 | 4/4 | -28.1% / -81.4% / -84.6% |\n"),
            std::string::npos)
      << md;
}

TEST_F(ComparisonWriter, JsonCarriesTheSetupAndEachRowsEvaluation) {
  write_comparison(dir_, setup_, rows_);
  const std::string json = read(dir_ / "comparison.json");
  EXPECT_EQ(json.substr(0, json.find("\"rows\"")),
            "{\n  \"scenario\": \"sar\",\n  \"iterations\": 3,\n  \"episodes_per_iteration\": 2,\n"
            "  \"seed\": 1,\n  \"eval_seeds\": \"1-3\",\n  \"reward\": \"conflicts\",\n  ");
  EXPECT_NE(json.find("{\"method\": \"acbba\", \"train_s\": null, \"eval\": {"), std::string::npos);
  EXPECT_NE(json.find("{\"method\": \"mocpo\", \"train_s\": 12.3, \"eval\": {"), std::string::npos);
  const std::string tail = "}\n  ]\n}\n";
  ASSERT_GT(json.size(), tail.size());
  EXPECT_EQ(json.substr(json.size() - tail.size()), tail);
  // Each row's evaluation is tacc_eval's summary as it was.
  const auto at = json.find("\"eval\": ", json.find("\"mocpo\"")) + 8;
  const auto end = json.rfind("}\n  ]");
  idl::EvalSummary back;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json.substr(at, end - at), &back).ok())
      << json.substr(at, end - at);
  EXPECT_DOUBLE_EQ(back.convergence_ms().mean(), 220.8);
}

TEST_F(ComparisonWriter, CurvesScriptPlotsEveryMethodsTrainingCsv) {
  write_curves_script(dir_, setup_, {all_methods()[0], all_methods()[3]});
  const std::string gp = read(dir_ / "curves.gp");
  EXPECT_NE(gp.find("set output '" + (dir_ / "curves.png").string() + "'"), std::string::npos);
  EXPECT_NE(gp.find("set title 'episode reward = -(conflicts summed over frames)'"),
            std::string::npos);
  EXPECT_NE(gp.find("'" + (dir_ / "train" / "a2po" / "training.csv").string() +
                    "' every ::1 using 1:($7) with lines lt 2 title 'a2po'"),
            std::string::npos)
      << gp;
  EXPECT_EQ(gp.find("c_sup (cost limit)"), std::string::npos) << "no limit given, none drawn";
  setup_.reward = "eq3";
  write_curves_script(dir_, setup_, {all_methods()[0]});
  EXPECT_NE(read(dir_ / "curves.gp").find("'episode reward (eq. 3)'"), std::string::npos);
}

TEST_F(ComparisonWriter, CurvesDrawOneLegendTheLimitAndKeepOutliersFromFlatteningAPanel) {
  // Two methods' training.csv, one with a single iteration 100 times worse than the rest.
  const std::vector<Method> methods = {all_methods()[0], all_methods()[3]};
  for (const Method& m : methods) {
    fs::create_directories(dir_ / "train" / m.name);
    std::ofstream csv(dir_ / "train" / m.name / "training.csv");
    csv << "iteration,episodes,samples,episode_reward,conflict_ratio,bytes_per_frame,"
           "convergence_frame,converged_share,lambda,mean_cost_kb\n";
    for (int i = 1; i <= 40; ++i)
      csv << i << ",4,100," << (i == 20 && m.name == "a2po" ? -8000 : -80 + i % 5) << ",0,"
          << 400 + i << "," << 40 + i % 3 << ",1,0.1," << 0.03 + 0.001 * (i % 4) << "\n";
  }
  setup_.cost_limit_bytes = 40;
  write_curves_script(dir_, setup_, methods);
  const std::string gp = read(dir_ / "curves.gp");
  EXPECT_NE(gp.find("limit = 40"), std::string::npos) << gp;
  EXPECT_NE(gp.find("title 'c_sup (cost limit)'"), std::string::npos);
  size_t keys = 0;
  for (size_t at = gp.find("set key at"); at != std::string::npos;
       at = gp.find("set key at", at + 1))
    ++keys;
  EXPECT_EQ(keys, 1u) << "one legend for the four panels";
  auto r = run_process({"gnuplot", (dir_ / "curves.gp").string()});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->exit_code(), 0) << r->err;
  EXPECT_EQ(r->err, "") << "gnuplot warned";
  EXPECT_GT(fs::file_size(dir_ / "curves.png"), 10000u);
}

TEST(FormatFixed, NanIsEmpty) {
  EXPECT_EQ(format_fixed(1.26, 1), "1.3");
  EXPECT_EQ(format_fixed(2.5, 3), "2.500");
  EXPECT_EQ(format_fixed(std::numeric_limits<double>::quiet_NaN(), 2), "");
}

}  // namespace
}  // namespace tacc::launch
