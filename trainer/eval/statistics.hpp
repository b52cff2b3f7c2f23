// Summary statistics of per-seed results: the mean, the half-width of its 95% confidence interval
// (Student t) and the change against a baseline. The one home of this arithmetic: tacc_eval's
// summary.json and whatever reports means over seeds use it.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace tacc::trainer {

// The two-sided 95% Student t quantile t_{0.975}(df): tabulated (3 decimals) for df = 1..30,
// 1.96 + 2.5 / df beyond (within 0.003 of the exact value), 0 for df < 1.
double t95(int df);

// The arithmetic mean, summed as x_i / n (0 for an empty sample).
double mean(const std::vector<double>& x);

// The unbiased sample variance around `m` (the sample's mean): sum (x_i - m)^2 / (n - 1); 0 for
// fewer than two values.
double sample_variance(const std::vector<double>& x, double m);

// Half-width of the 95% confidence interval of the mean: t95(n - 1) * sqrt(s^2 / n); 0 for fewer
// than two values.
double ci95_half_width(const std::vector<double>& x);

// (value - base) / |base| * 100: the change against `base` in percent; 0 when base is 0.
double change_pct(double value, double base);

// The change against `base` where one is defined: none against a mean of 0 (a baseline without
// values has mean 0 too), which the tables print as "-" (change_text).
std::optional<double> defined_change_pct(double value, double base);

// "+12.3%", or "-" where no change is defined.
std::string change_text(bool defined, double change_pct);

// The mean of `x` with its 95% CI, and the same seeds' baseline mean and the change against it.
struct Estimate {
  double mean = 0.0;
  double ci95 = 0.0;  // half-width
  double baseline_mean = 0.0;
  double change_pct = 0.0;
};

// `x` and `baseline`: the values of the same seeds under the method and under the baseline.
Estimate estimate(const std::vector<double>& x, const std::vector<double>& baseline);

}  // namespace tacc::trainer
