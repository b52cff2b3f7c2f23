// Template bodies of agent/allocation/bundle.hpp.
#pragma once

#include <algorithm>

namespace tacc::agent {

inline bool Bundle::contains(int task) const {
  return std::find(tasks.begin(), tasks.end(), task) != tasks.end();
}

inline bool can_win(Bid gain, int agent, const TaskBelief& b) {
  return gain > 0.0f && beats(gain, agent, b.bid, b.winner);
}

template <typename OnBid>
void build_bundle(const Scorer& scorer, Bundle& bundle, std::vector<TaskBelief>& beliefs,
                  OnBid&& on_bid) {
  const int agent = scorer.agent();
  while (static_cast<int>(bundle.tasks.size()) < scorer.capacity()) {
    // Warping: no announced bid exceeds a bid before it in the bundle.
    const bool warp = scorer.warps_bids() && !bundle.bids.empty();
    const Bid cap = warp ? *std::min_element(bundle.bids.begin(), bundle.bids.end()) : 0.0f;
    thread_local Scorer::PreparedPath prepared;
    scorer.prepare(bundle.path, &prepared);
    int best_task = -1, best_pos = -1;
    Bid best_gain = 0.0f, best_bid = 0.0f;
    for (int k = 0; k < scorer.num_tasks(); ++k) {
      if (bundle.contains(k)) continue;
      const Scorer::Insertion ins = scorer.best_insertion(prepared, k);
      if (!ins.feasible()) continue;
      const Bid gain = quantize_bid(ins.gain);
      const Bid bid = warp ? std::min(gain, cap) : gain;
      if (!can_win(bid, agent, beliefs[k])) continue;
      // The largest marginal gain; the warped bid is a non-decreasing function of it, so this is
      // also the largest bid, its ties broken by the gain.
      if (best_task < 0 || gain > best_gain) {
        best_task = k;
        best_pos = ins.position;
        best_gain = gain;
        best_bid = bid;
      }
    }
    if (best_task < 0) return;
    bundle.tasks.push_back(best_task);
    bundle.bids.push_back(best_bid);
    bundle.path.insert(bundle.path.begin() + best_pos, best_task);
    beliefs[best_task].winner = agent;
    beliefs[best_task].bid = best_bid;
    on_bid(best_task);
  }
}

template <typename OnReset>
int release_outbid(int agent, Bundle& bundle, std::vector<TaskBelief>& beliefs,
                   OnReset&& on_reset) {
  const int n = static_cast<int>(bundle.tasks.size());
  int first = n;
  for (int i = 0; i < n; ++i) {
    if (beliefs[bundle.tasks[i]].winner != agent) {
      first = i;
      break;
    }
  }
  if (first == n) return 0;
  for (int i = first + 1; i < n; ++i) {
    const int t = bundle.tasks[i];
    beliefs[t].winner = kNoAgent;
    beliefs[t].bid = 0.0f;
    on_reset(t);
  }
  const int removed = n - first;
  for (int i = first; i < n; ++i) {
    const int t = bundle.tasks[i];
    bundle.path.erase(std::find(bundle.path.begin(), bundle.path.end(), t));
  }
  bundle.tasks.resize(first);
  bundle.bids.resize(first);
  return removed;
}

}  // namespace tacc::agent
