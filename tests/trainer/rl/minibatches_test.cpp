#include "trainer/rl/minibatches.hpp"

#include <gtest/gtest.h>

#include <numeric>
#include <set>

namespace tacc::trainer {
namespace {

// The schedule is the loop MOCPO always ran: the order shuffled in place at the start of each
// epoch, cut in runs of `minibatch`, drawing from the learner's stream in that order.
TEST(MinibatchSchedule, IsTheInPlaceShuffleOfEveryEpochCutInMinibatches) {
  const size_t n = 11;
  const int epochs = 3, minibatch = 4;
  Rng expected_rng(42), rng(42);
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::vector<std::vector<size_t>> expected;
  for (int e = 0; e < epochs; ++e) {
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[expected_rng.below(i)]);
    for (size_t start = 0; start < n; start += minibatch)
      expected.emplace_back(order.begin() + start, order.begin() + std::min(n, start + minibatch));
  }
  MinibatchSchedule s(n, epochs, minibatch, rng);
  EXPECT_EQ(s.batches(), 9);
  std::vector<std::vector<size_t>> got;
  s.for_each_batch([&](std::span<const size_t> b) { got.emplace_back(b.begin(), b.end()); });
  EXPECT_EQ(got, expected);
  EXPECT_EQ(rng.next(), expected_rng.next());  // the stream is where the loop left it
}

TEST(MinibatchSchedule, DrawsOnFirstUseAndRepeatsItselfAfter) {
  Rng a(7), b(7);
  MinibatchSchedule first(20, 2, 8, a), second(20, 2, 8, b);
  const std::vector<size_t> last = second.order(1);  // draws epochs 0 and 1
  EXPECT_EQ(first.order(0), second.order(0));
  EXPECT_EQ(first.order(1), last);
  EXPECT_EQ(a.next(), b.next());
  int visits = 0;
  std::multiset<size_t> seen;
  first.for_each_batch([&](std::span<const size_t> batch) {
    ++visits;
    seen.insert(batch.begin(), batch.end());
  });
  EXPECT_EQ(visits, first.batches());
  EXPECT_EQ(seen.size(), 40u);  // every sample once per epoch
  for (size_t i = 0; i < 20; ++i) EXPECT_EQ(seen.count(i), 2u);
  EXPECT_EQ(a.next(), b.next());  // for_each_batch drew nothing more
}

}  // namespace
}  // namespace tacc::trainer
