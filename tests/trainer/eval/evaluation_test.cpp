#include "trainer/eval/evaluation.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>

#include "agent/common/json_output.hpp"

namespace tacc::trainer {
namespace {

namespace fs = std::filesystem;

EvaluationOptions options(const std::string& gate, uint64_t first, uint64_t last, int threads) {
  EvaluationOptions o;
  o.scenario_path = std::string(TACC_SOURCE_DIR) + "/launch/scenarios/sar_10uav_20tasks.json";
  o.gate_name = gate;
  auto g = agent::parse_gate(gate == "acbba" ? "full" : gate);
  EXPECT_TRUE(g.ok());
  o.gate = *g;
  o.first_seed = first;
  o.last_seed = last;
  o.threads = threads;
  return o;
}

TEST(Evaluation, ThreadsDoNotChangeTheSummary) {
  int calls = 0, last_done = 0;
  auto one = evaluate(options("event", 1, 3, 1), [&](int done, int total) {
    ++calls;
    last_done = done;
    EXPECT_EQ(total, 3);
  });
  auto two = evaluate(options("event", 1, 3, 2));
  ASSERT_TRUE(one.ok()) << one.error().message;
  ASSERT_TRUE(two.ok()) << two.error().message;
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(last_done, 3);
  EXPECT_EQ(one->SerializeAsString(), two->SerializeAsString());
  EXPECT_EQ(one->gate(), "event");
  EXPECT_EQ(one->first_seed(), 1u);
  EXPECT_EQ(one->last_seed(), 3u);
  EXPECT_EQ(one->episodes(), 3);
  // The event gate sends less than always-transmit.
  EXPECT_LT(one->overhead_bytes_per_frame().mean(), one->overhead_bytes_per_frame().acbba_mean());
  EXPECT_LT(one->overhead_bytes_per_frame().change_vs_acbba_pct(), 0.0);
}

TEST(Evaluation, AcbbaAgainstItselfChangesNothing) {
  auto s = evaluate(options("acbba", 2, 3, 2));
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->gate(), "acbba");
  for (const idl::Estimate* e : {&s->conflict_ratio(), &s->overhead_bytes_per_frame(),
                                 &s->convergence_frames(), &s->total_reward()}) {
    EXPECT_EQ(e->mean(), e->acbba_mean());
    EXPECT_EQ(e->change_vs_acbba_pct(), 0.0);
    // A change is defined only against a mean other than 0.
    EXPECT_EQ(e->has_change_vs_acbba_pct(), e->acbba_mean() != 0) << e->acbba_mean();
  }
}

TEST(Evaluation, AMissingScenarioIsNotFound) {
  EvaluationOptions o = options("event", 1, 1, 1);
  o.scenario_path = "/nonexistent/scenario.json";
  auto s = evaluate(o);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, Code::kNotFound);
}

TEST(Evaluation, TheSummaryIsWrittenAsJsonAndPrintedAsATable) {
  idl::EvalSummary s;
  s.set_scenario("sar");
  s.set_gate("event");
  s.set_first_seed(1);
  s.set_last_seed(4);
  s.set_episodes(4);
  s.set_converged_episodes(3);
  s.mutable_overhead_bytes_per_frame()->set_mean(120.5);
  s.mutable_overhead_bytes_per_frame()->set_ci95(3.25);
  s.mutable_overhead_bytes_per_frame()->set_acbba_mean(1000);
  s.mutable_overhead_bytes_per_frame()->set_change_vs_acbba_pct(-87.95);
  const std::string table = summary_table(s);
  EXPECT_EQ(table.substr(0, table.find('\n')), "sar, gate event, seeds 1-4, 3/4 conflict-free");
  EXPECT_NE(table.find("overhead (B/frame)            120.500 +- 3.250    (ACBBA   1000.000, "
                       "-88.0%)\n"),
            std::string::npos)
      << table;
  // No change against an ACBBA mean of 0 (here every other metric): "-", not "+0.0%".
  EXPECT_NE(table.find("conflict ratio                  0.000 +- 0.000    (ACBBA      0.000, -)\n"),
            std::string::npos)
      << table;
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 7);

  const fs::path dir =
      fs::temp_directory_path() / ("tacc_evaluation_test_" + std::to_string(getpid())) / "out";
  ASSERT_TRUE(write_summary(dir, s).ok());
  idl::EvalSummary back;
  ASSERT_TRUE(read_json_file((dir / "summary.json").string(), &back));
  EXPECT_EQ(back.SerializeAsString(), s.SerializeAsString());
  fs::remove_all(dir.parent_path());
}

}  // namespace
}  // namespace tacc::trainer
