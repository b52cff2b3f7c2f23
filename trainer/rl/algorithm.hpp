// The learning algorithms of the gate (tacc_trainer --algorithm): MOCPO (trainer/rl/mocpo.hpp)
// and the MARL baselines of the paper's comparison (trainer/rl/baselines.hpp), all actor updates
// on the same samples, critic and penalty network.
#pragma once

#include <string>

#include "agent/common/status.hpp"

namespace tacc::trainer {

enum class Algorithm { kMocpo, kA2po, kHatrpo, kMacpo };
// "mocpo" | "a2po" | "hatrpo" | "macpo".
const char* to_string(Algorithm a);
// The inverse of to_string(); false (and *out untouched) for any other text.
Result<Algorithm> parse_algorithm(const std::string& text);

}  // namespace tacc::trainer
