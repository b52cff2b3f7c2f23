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

bool parse_algorithm(const std::string& text, Algorithm* out) {
  for (Algorithm a : {Algorithm::kMocpo, Algorithm::kA2po, Algorithm::kHatrpo, Algorithm::kMacpo})
    if (text == to_string(a)) {
      *out = a;
      return true;
    }
  return false;
}

}  // namespace tacc::trainer
