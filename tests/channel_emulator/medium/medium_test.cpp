#include "channel_emulator/medium/medium.hpp"

#include <gtest/gtest.h>

#include <map>

namespace tacc::channel {
namespace {

TEST(IdealMedium, EveryMessageReachesEveryOtherAgentAtTheNextStep) {
  IdealMedium m(4);
  m.send(1, 2, {1, 2, 3});
  m.send(1, 0, {9});
  EXPECT_FALSE(m.idle());
  const auto d = m.deliver(2);
  ASSERT_EQ(d.size(), 6u);
  std::map<int, int> per_receiver;
  for (const auto& x : d) {
    EXPECT_NE(x.receiver, x.sender);
    EXPECT_EQ(x.sent_step, 1);
    ++per_receiver[x.receiver];
  }
  EXPECT_EQ(per_receiver[0], 1);
  EXPECT_EQ(per_receiver[1], 2);
  EXPECT_TRUE(m.idle());
}

// 20% loss, delays in [1, 3]: with 40000 (message, receiver) pairs, the observed loss is within
// 0.01 of 0.2 (about 5 standard deviations), every delay is in range and reordering happens.
TEST(LossyMedium, LosesDelaysAndReordersAsConfigured) {
  LossyMediumOptions o;
  o.loss_probability = 0.2;
  o.max_delay_steps = 3;
  o.seed = 11;
  LossyMedium m(5, o);
  int sent_pairs = 0, delivered = 0, reordered = 0;
  std::map<int, int> delays;
  for (int step = 1; step <= 2000; ++step) {
    for (int s = 0; s < 5; ++s) {
      m.send(step, s, {static_cast<uint8_t>(s)});
      sent_pairs += 4;
    }
    int last_sent = -1;
    for (const auto& d : m.deliver(step + 1)) {
      ++delivered;
      ++delays[step + 1 - d.sent_step];
      if (d.sent_step < last_sent) ++reordered;
      last_sent = d.sent_step;
    }
  }
  for (int step = 2002; step <= 2005; ++step) delivered += static_cast<int>(m.deliver(step).size());
  EXPECT_TRUE(m.idle());
  const double loss = 1.0 - static_cast<double>(delivered) / sent_pairs;
  EXPECT_NEAR(loss, 0.2, 0.01);
  EXPECT_EQ(delays.begin()->first, 1);
  EXPECT_EQ(delays.rbegin()->first, 3);
  EXPECT_GT(reordered, 0);
}

TEST(LossyMedium, IsAPureFunctionOfItsSeed) {
  auto run = [](uint64_t seed) {
    LossyMediumOptions o;
    o.seed = seed;
    LossyMedium m(6, o);
    std::vector<int> trace;
    for (int step = 1; step <= 50; ++step) {
      for (int s = 0; s < 6; ++s) m.send(step, s, {static_cast<uint8_t>(step)});
      for (const auto& d : m.deliver(step + 1))
        trace.push_back(d.sender * 1000 + d.receiver * 10 + d.bytes[0]);
    }
    return trace;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

}  // namespace
}  // namespace tacc::channel
