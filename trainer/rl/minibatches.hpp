// The minibatches of one learner iteration, shared by the actor update that steps on them (MOCPO's)
// and the critic and penalty regressions, so that both visit the samples in the same order.
#pragma once

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <span>
#include <utility>
#include <vector>

#include "agent/common/random.hpp"

namespace tacc::trainer {

// `epochs` passes over n samples: epoch e visits them in order(e), a Fisher-Yates shuffle of
// epoch e-1's order (of the identity for e = 0), cut in runs of `minibatch` (the last may be
// shorter). An epoch's order is drawn from `rng` when first asked for, so whoever needs the
// schedule first draws it from the stream at that point; later users get the same orders.
// Holds `rng` by reference. Not thread-safe.
class MinibatchSchedule {
 public:
  MinibatchSchedule(size_t n, int epochs, int minibatch, Rng& rng)
      : n_(n), epochs_(epochs), minibatch_(static_cast<size_t>(minibatch)), rng_(rng) {
    orders_.reserve(std::max(epochs, 0));  // order() references stay valid
  }

  int epochs() const { return epochs_; }
  // Minibatches over all epochs.
  int batches() const { return epochs_ * static_cast<int>((n_ + minibatch_ - 1) / minibatch_); }

  // The visiting order of `epoch` (0 <= epoch < epochs()).
  const std::vector<size_t>& order(int epoch) {
    while (static_cast<int>(orders_.size()) <= epoch) {
      std::vector<size_t> next(n_);
      if (orders_.empty())
        std::iota(next.begin(), next.end(), 0);
      else
        next = orders_.back();
      for (size_t i = next.size(); i > 1; --i) std::swap(next[i - 1], next[rng_.below(i)]);
      orders_.push_back(std::move(next));
    }
    return orders_[epoch];
  }

  // visit(batch) for every minibatch, epoch by epoch; `batch` holds sample indices.
  template <class Visit>
  void for_each_batch(Visit&& visit) {
    for (int e = 0; e < epochs_; ++e) {
      const std::vector<size_t>& o = order(e);
      for (size_t start = 0; start < o.size(); start += minibatch_)
        visit(std::span<const size_t>(o).subspan(start, std::min(minibatch_, o.size() - start)));
    }
  }

 private:
  size_t n_;
  int epochs_;
  size_t minibatch_;
  Rng& rng_;
  std::vector<std::vector<size_t>> orders_;
};

}  // namespace tacc::trainer
