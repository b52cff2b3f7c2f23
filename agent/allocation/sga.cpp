#include "agent/allocation/sga.hpp"

#include <algorithm>

#include "agent/allocation/scoring.hpp"

namespace tacc::agent {

std::vector<Bundle> sequential_greedy(const Scenario& scenario) {
  const int n = scenario.num_agents(), m = scenario.num_tasks();
  std::vector<Scorer> scorers;
  scorers.reserve(n);
  for (int a = 0; a < n; ++a) scorers.emplace_back(scenario, a);
  std::vector<Bundle> bundles(n);
  std::vector<bool> assigned(m, false);

  // gain[a][k], bid[a][k], position[a][k]: cached best insertion; only the agent that grew is
  // recomputed.
  std::vector<std::vector<Bid>> gain(n, std::vector<Bid>(m, 0.0f));
  std::vector<std::vector<Bid>> bid(n, std::vector<Bid>(m, 0.0f));
  std::vector<std::vector<int>> position(n, std::vector<int>(m, -1));
  auto refresh = [&](int a) {
    const Bundle& b = bundles[a];
    const bool warp = scorers[a].warps_bids() && !b.bids.empty();
    const Bid cap = warp ? *std::min_element(b.bids.begin(), b.bids.end()) : 0.0f;
    Scorer::PreparedPath prepared;
    scorers[a].prepare(b.path, &prepared);
    for (int k = 0; k < m; ++k) {
      position[a][k] = -1;
      if (assigned[k] || static_cast<int>(b.tasks.size()) >= scorers[a].capacity()) continue;
      const auto ins = scorers[a].best_insertion(prepared, k);
      if (!ins.feasible()) continue;
      gain[a][k] = quantize_bid(ins.gain);
      bid[a][k] = warp ? std::min(gain[a][k], cap) : gain[a][k];
      if (bid[a][k] > 0.0f) position[a][k] = ins.position;
    }
  };
  for (int a = 0; a < n; ++a) refresh(a);

  while (true) {
    int best_a = -1, best_k = -1;
    for (int a = 0; a < n; ++a)
      for (int k = 0; k < m; ++k) {
        if (assigned[k] || position[a][k] < 0) continue;
        // Strictly larger bid, or (same agent) the same bid with a larger gain: ties between
        // agents go to the lower id, within one agent to the larger gain, then the lower task.
        const bool better =
            best_a < 0 || bid[a][k] > bid[best_a][best_k] ||
            (a == best_a && bid[a][k] == bid[best_a][best_k] && gain[a][k] > gain[best_a][best_k]);
        if (better) {
          best_a = a;
          best_k = k;
        }
      }
    if (best_a < 0) break;
    Bundle& b = bundles[best_a];
    b.tasks.push_back(best_k);
    b.bids.push_back(bid[best_a][best_k]);
    b.path.insert(b.path.begin() + position[best_a][best_k], best_k);
    assigned[best_k] = true;
    for (int a = 0; a < n; ++a) position[a][best_k] = -1;
    refresh(best_a);
  }
  return bundles;
}

}  // namespace tacc::agent
