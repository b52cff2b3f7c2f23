#include "trainer/rl/experience.hpp"

#include <algorithm>
#include <set>

namespace tacc::trainer {

const char* to_string(Aggregation a) {
  switch (a) {
    case Aggregation::kSplice: return "splice";
    case Aggregation::kPad: return "pad";
    case Aggregation::kDiscard: return "discard";
  }
  return "?";
}

Result<Aggregation> parse_aggregation(const std::string& text) {
  for (Aggregation a : {Aggregation::kSplice, Aggregation::kPad, Aggregation::kDiscard})
    if (text == to_string(a)) return a;
  return Error::invalid_argument("must be splice, pad or discard, got '" + text + "'");
}

namespace {

// Sum of reward[f] for f in (from, to], clipped to the recorded frames.
double accrue(const std::vector<double>& reward, int from, int to) {
  double s = 0.0;
  for (int f = std::max(from + 1, 1); f <= to && f < static_cast<int>(reward.size()); ++f)
    s += reward[f];
  return s;
}

}  // namespace

std::vector<std::vector<Step>> aggregate(const std::vector<Decision>& decisions,
                                         const std::vector<double>& reward, int num_agents,
                                         Aggregation how) {
  const int end = static_cast<int>(reward.size()) - 1;  // last frame
  std::vector<std::vector<Decision>> mine(num_agents);
  for (const Decision& d : decisions)
    if (d.agent >= 0 && d.agent < num_agents) mine[d.agent].push_back(d);
  for (auto& v : mine)
    std::sort(v.begin(), v.end(),
              [](const Decision& a, const Decision& b) { return a.frame < b.frame; });

  std::vector<std::vector<Step>> out(num_agents);
  if (how == Aggregation::kPad) {
    std::set<int> grid;
    for (const Decision& d : decisions) grid.insert(d.frame);
    const std::vector<int> frames(grid.begin(), grid.end());
    for (int a = 0; a < num_agents; ++a) {
      size_t next = 0;
      for (size_t g = 0; g < frames.size(); ++g) {
        Step s;
        if (next < mine[a].size() && mine[a][next].frame == frames[g]) {
          s.decision = mine[a][next++];
        } else {
          // A placeholder: the agent's state is what it last observed (zeros before its first
          // decision); it takes no action and spends nothing.
          s.padded = true;
          if (next > 0) s.decision.observation = mine[a][next - 1].observation;
          s.decision.agent = a;
          s.decision.frame = frames[g];
          s.decision.episode = next > 0          ? mine[a][next - 1].episode
                               : mine[a].empty() ? 0
                                                 : mine[a][0].episode;
        }
        s.reward = accrue(reward, frames[g], g + 1 < frames.size() ? frames[g + 1] : end);
        out[a].push_back(s);
      }
      if (!out[a].empty()) out[a].back().last = true;
    }
    return out;
  }
  for (int a = 0; a < num_agents; ++a) {
    for (size_t k = 0; k < mine[a].size(); ++k) {
      Step s;
      s.decision = mine[a][k];
      const int f = s.decision.frame;
      const int next = k + 1 < mine[a].size() ? mine[a][k + 1].frame : end;
      s.reward = how == Aggregation::kSplice ? accrue(reward, f, next) : accrue(reward, f, f + 1);
      out[a].push_back(s);
    }
    if (!out[a].empty()) out[a].back().last = true;
  }
  return out;
}

}  // namespace tacc::trainer
