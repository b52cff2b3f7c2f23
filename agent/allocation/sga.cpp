#include "agent/allocation/sga.hpp"

#include "agent/allocation/scoring.hpp"

namespace tacc::agent {

std::vector<Bundle> sequential_greedy(const Scenario& scenario) {
  const int n = scenario.num_agents(), m = scenario.num_tasks();
  std::vector<Scorer> scorers;
  scorers.reserve(n);
  for (int a = 0; a < n; ++a) scorers.emplace_back(scenario, a);
  std::vector<Bundle> bundles(n);
  std::vector<bool> assigned(m, false);

  // gain[a][k], position[a][k]: cached best insertion; only the agent that grew is recomputed.
  std::vector<std::vector<Bid>> gain(n, std::vector<Bid>(m, 0.0f));
  std::vector<std::vector<int>> position(n, std::vector<int>(m, -1));
  auto refresh = [&](int a) {
    for (int k = 0; k < m; ++k) {
      position[a][k] = -1;
      if (assigned[k] || static_cast<int>(bundles[a].tasks.size()) >= scorers[a].capacity())
        continue;
      const auto ins = scorers[a].best_insertion(bundles[a].path, k);
      if (!ins.feasible()) continue;
      gain[a][k] = quantize_bid(ins.gain);
      if (gain[a][k] > 0.0f) position[a][k] = ins.position;
    }
  };
  for (int a = 0; a < n; ++a) refresh(a);

  while (true) {
    int best_a = -1, best_k = -1;
    for (int a = 0; a < n; ++a)
      for (int k = 0; k < m; ++k) {
        if (assigned[k] || position[a][k] < 0) continue;
        if (best_a < 0 || gain[a][k] > gain[best_a][best_k]) {
          best_a = a;
          best_k = k;
        }
      }
    if (best_a < 0) break;
    Bundle& b = bundles[best_a];
    b.tasks.push_back(best_k);
    b.bids.push_back(gain[best_a][best_k]);
    b.path.insert(b.path.begin() + position[best_a][best_k], best_k);
    assigned[best_k] = true;
    for (int a = 0; a < n; ++a) position[a][best_k] = -1;
    refresh(best_a);
  }
  return bundles;
}

}  // namespace tacc::agent
