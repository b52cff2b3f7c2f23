#include "trainer/eval/statistics.hpp"

#include <cmath>
#include <cstdio>

namespace tacc::trainer {

double t95(int df) {
  static const double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                 2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                 2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                 2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (df < 1) return 0.0;
  return df <= 30 ? table[df - 1] : 1.96 + 2.5 / df;
}

// Summed as v / n, in order: summary.json's figures depend on the rounding.
double mean(const std::vector<double>& x) {
  const int n = static_cast<int>(x.size());
  double m = 0;
  for (double v : x) m += v / n;
  return m;
}

double sample_variance(const std::vector<double>& x, double m) {
  const int n = static_cast<int>(x.size());
  double var = 0;
  for (double v : x) var += (v - m) * (v - m);
  return n > 1 ? var / (n - 1) : 0.0;
}

double ci95_half_width(const std::vector<double>& x) {
  const int n = static_cast<int>(x.size());
  return n > 1 ? t95(n - 1) * std::sqrt(sample_variance(x, mean(x)) / n) : 0.0;
}

double change_pct(double value, double base) {
  return base != 0 ? (value - base) / std::abs(base) * 100 : 0.0;
}

std::optional<double> defined_change_pct(double value, double base) {
  if (base == 0) return std::nullopt;
  return change_pct(value, base);
}

std::string change_text(bool defined, double change_pct) {
  if (!defined) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%+.1f%%", change_pct);
  return text;
}

Estimate estimate(const std::vector<double>& x, const std::vector<double>& baseline) {
  Estimate e;
  e.mean = mean(x);
  e.ci95 = ci95_half_width(x);
  e.baseline_mean = mean(baseline);
  e.change_pct = change_pct(e.mean, e.baseline_mean);
  return e;
}

}  // namespace tacc::trainer
