// The comparison tacc_experiment writes (Fig. 4 from our own runs), one row per evaluated gate:
//   DIR/comparison.csv   every figure: mean, 95% CI half-width and % vs ACBBA per metric
//   DIR/comparison.json  the setup and each row's tacc_eval summary
//   DIR/comparison.md    the table people read, with the paper's figures next to ours
//   DIR/curves.gp        the gnuplot script of the training curves (DIR/curves.png)
// The estimates (mean, ci95, change vs ACBBA) are tacc_eval's, taken as they are.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "idl/eval_summary.pb.h"
#include "launch/experiments/experiment_methods.hpp"

namespace tacc::launch {

// What the comparison was run with (the headers of the JSON and Markdown files).
struct ComparisonSetup {
  std::string scenario;  // the scenario's name
  int64_t iterations = 0, episodes_per_iteration = 0;
  uint64_t seed = 0;
  std::string eval_seeds;  // "A-B"
  std::string reward;      // eq3 | conflicts
  // The cost limit c_sup the methods trained with, bytes per decision (NaN: not given, derived by
  // each run; the curves then draw no limit).
  double cost_limit_bytes = std::numeric_limits<double>::quiet_NaN();
};

struct ComparisonRow {
  std::string name;  // acbba, event, <method>, <method>-sampled
  idl::EvalSummary eval;
  double train_s = std::numeric_limits<double>::quiet_NaN();  // NaN: not trained (a reference)
  const Method* method = nullptr;  // the learned method (its paper figures), or null
};

// printf("%.*f"); "" for NaN.
std::string format_fixed(double v, int precision);

// Writes comparison.csv, comparison.json and comparison.md into `dir`.
void write_comparison(const std::filesystem::path& dir, const ComparisonSetup& setup,
                      const std::vector<ComparisonRow>& rows);

// Writes DIR/curves.gp: reward, overhead and convergence per iteration from each method's
// DIR/train/<method>/training.csv, drawing DIR/curves.png.
void write_curves_script(const std::filesystem::path& dir, const ComparisonSetup& setup,
                         const std::vector<Method>& methods);

}  // namespace tacc::launch
