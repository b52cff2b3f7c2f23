#include "trainer/rl/algorithm.hpp"

namespace tacc::trainer {

const char* to_string(Algorithm a) {
  switch (a) {
    case Algorithm::kMocpo: return "mocpo";
    case Algorithm::kA2po: return "a2po";
    case Algorithm::kHatrpo: return "hatrpo";
    case Algorithm::kMacpo: return "macpo";
  }
  return "?";
}

Result<Algorithm> parse_algorithm(const std::string& text) {
  for (Algorithm a : {Algorithm::kMocpo, Algorithm::kA2po, Algorithm::kHatrpo, Algorithm::kMacpo})
    if (text == to_string(a)) return a;
  return Error::invalid_argument("must be mocpo, a2po, hatrpo or macpo, got '" + text + "'");
}

}  // namespace tacc::trainer
