#include "agent/scenario/parameters.hpp"

#include <cmath>
#include <sstream>

namespace tacc::agent {

namespace {

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string integer(double v) { return std::to_string(static_cast<long long>(v)); }

}  // namespace

std::string check_parameter(const ParameterSpec& p, double v) {
  switch (p.rule) {
    case Rule::kIntRange:
      if (v < p.min || v > p.max)
        return "must be in [" + integer(p.min) + ", " + integer(p.max) + "], got " + integer(v);
      break;
    case Rule::kAtMost:
      if (v > p.max) return "must be <= " + integer(p.max) + ", got " + integer(v);
      break;
    case Rule::kPositive:
      if (!std::isfinite(v) || v <= 0) return "must be > 0, got " + num(v);
      break;
    case Rule::kNonNegative:
      if (!std::isfinite(v) || v < 0) return "must be >= 0, got " + num(v);
      break;
    case Rule::kFinite:
      if (!std::isfinite(v)) return "must be finite, got " + num(v);
      break;
    case Rule::kProbability:
      if (!(v >= 0 && v <= 1)) return "must be in [0, 1], got " + num(v);
      break;
    case Rule::kCustom: break;
  }
  return {};
}

std::string parameters_markdown() {
  std::string out = "| parameter | default | unit | valid | meaning |\n|---|---|---|---|---|\n";
  for (const ParameterSpec& p : kParameters) {
    std::string valid;
    switch (p.rule) {
      case Rule::kIntRange:
      case Rule::kCustom: valid = "integer " + integer(p.min) + "-" + integer(p.max); break;
      case Rule::kAtMost: valid = "integer 0-" + integer(p.max); break;
      case Rule::kPositive: valid = "> 0"; break;
      case Rule::kNonNegative: valid = ">= 0"; break;
      case Rule::kFinite: valid = "finite"; break;
      case Rule::kProbability: valid = "0-1"; break;
    }
    out += "| `" + std::string(p.path) + "` | " + num(p.default_value) + " | " +
           std::string(p.unit) + " | " + valid + " | " + std::string(p.doc) + " |\n";
  }
  return out;
}

std::string limits_markdown() {
  std::string out = "| field | at most | measured |\n|---|---|---|\n";
  for (const ScenarioLimit& l : kScenarioLimits)
    out += "| `" + std::string(l.field) + "` | " + integer(l.max) + " | " + std::string(l.why) +
           " |\n";
  return out;
}

}  // namespace tacc::agent
