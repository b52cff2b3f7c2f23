// The environment's view of one frame: what every agent's bundle says, scored with the paper's
// shared reward. Eq. 4: Delta p_j = sum_{k != j} |p_j cap p_k| / n; eq. 3: the reward of a frame
// is the decrease of sum_j Delta p_j from the previous frame.
#pragma once

#include <vector>

namespace tacc::channel {

struct FrameTruth {
  int conflicted_tasks = 0;       // eq. 19 numerator
  double conflict_ratio = 0.0;    // eq. 19
  double summed_conflicts = 0.0;  // sum_j Delta p_{j}
  double reward = 0.0;            // eq. 3
};

class GroundTruth {
 public:
  GroundTruth(int num_agents, int num_tasks);
  // bundles[a] lists agent a's tasks; absent (dead) agents have empty bundles.
  FrameTruth update(const std::vector<std::vector<int>>& bundles);

 private:
  int n_, m_;
  double previous_ = 0.0;
  std::vector<int> holders_;
};

}  // namespace tacc::channel
