// The methods tacc_experiment compares (Fig. 4): how tacc_trainer trains each, and the paper's
// figures for it.
#pragma once

#include <string>
#include <vector>

#include "agent/common/status.hpp"

namespace tacc::launch {

struct Method {
  std::string name;
  std::vector<std::string> trainer_flags;  // added to tacc_trainer's command line
  // The paper's Fig. 4 / section IV figures, % vs ACBBA (NaN: not reported).
  double paper_conflicts, paper_overhead, paper_convergence;
};

// mocpo macpo hatrpo a2po mocpo-padding mocpo-discarding mocpo-unconstrained, in that order.
const std::vector<Method>& all_methods();

// "a,b,...": those methods in the order given; empty: all_methods(). Errors name --methods.
Result<std::vector<Method>> parse_methods(const std::string& list);

}  // namespace tacc::launch
