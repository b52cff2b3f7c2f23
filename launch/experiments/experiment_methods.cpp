#include "launch/experiments/experiment_methods.hpp"

#include <algorithm>
#include <limits>

#include "agent/common/cli_flags.hpp"

namespace tacc::launch {

namespace {
constexpr double kNa = std::numeric_limits<double>::quiet_NaN();
}  // namespace

const std::vector<Method>& all_methods() {
  static const std::vector<Method> m{
      {"mocpo", {"--algorithm", "mocpo"}, -28.13, -81.44, -84.61},
      {"macpo", {"--algorithm", "macpo"}, 520.77, kNa, kNa},
      // "HATRPO incurs significant communication overhead without reducing the conflict rate
      // (+17.69% vs. ACBBA)": which of the two the figure belongs to the text leaves open.
      {"hatrpo", {"--algorithm", "hatrpo"}, 17.69, kNa, kNa},
      {"a2po", {"--algorithm", "a2po"}, 2.59, -36.59, -40.49},
      {"mocpo-padding", {"--aggregation", "pad"}, (2.27 - 2.31) / 2.31 * 100, -29.03, -30.14},
      {"mocpo-discarding",
       {"--aggregation", "discard"},
       (1.95 - 2.31) / 2.31 * 100,
       -36.59,
       -36.30},
      {"mocpo-unconstrained", {"--unconstrained"}, 625.54, -89.51, -88.03},
  };
  return m;
}

Result<std::vector<Method>> parse_methods(const std::string& list) {
  if (list.empty()) return all_methods();
  std::vector<Method> methods;
  for (const std::string& name : split_list(list)) {
    auto it = std::find_if(all_methods().begin(), all_methods().end(),
                           [&](const Method& m) { return m.name == name; });
    if (it == all_methods().end())
      return Error::invalid_argument("--methods: unknown method '" + name + "'");
    methods.push_back(*it);
  }
  return methods;
}

}  // namespace tacc::launch
