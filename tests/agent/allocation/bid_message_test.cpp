#include "agent/allocation/bid_message.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "agent/common/random.hpp"

namespace tacc::agent {
namespace {

const DecodeLimits kLimits{4, 10};

BidMessage acbba_message() {
  BidMessage m;
  m.protocol = Protocol::kAcbba;
  m.sender = 2;
  m.entries = {{3, 1, 0.5f, 1025}, {7, kNoAgent, 0.0f, 2050}, {0, 3, 1.25f, 9}};
  return m;
}

BidMessage cbba_message() {
  BidMessage m;
  m.protocol = Protocol::kCbba;
  m.sender = 1;
  m.entries = {{0, 1, 0.5f, 0}, {1, kNoAgent, 0.0f, 0}};
  m.timestamps = {3, 4, 0, 1};
  return m;
}

void expect_same(const BidMessage& a, const BidMessage& b) {
  ASSERT_EQ(a.protocol, b.protocol);
  EXPECT_EQ(a.sender, b.sender);
  ASSERT_EQ(a.entries.size(), b.entries.size());
  for (size_t i = 0; i < a.entries.size(); ++i) {
    EXPECT_EQ(a.entries[i].task, b.entries[i].task);
    EXPECT_EQ(a.entries[i].winner, b.entries[i].winner);
    EXPECT_EQ(a.entries[i].bid, b.entries[i].bid);
    EXPECT_EQ(a.entries[i].time, b.entries[i].time);
  }
  EXPECT_EQ(a.timestamps, b.timestamps);
}

TEST(BidMessage, RoundTripsWithExactSizes) {
  const BidMessage a = acbba_message();
  const auto bytes = encode(a);
  EXPECT_EQ(bytes.size(), 6u + 3 * 12);
  EXPECT_EQ(encoded_size(a), bytes.size());
  auto back = decode(bytes, kLimits);
  ASSERT_TRUE(back.ok()) << back.error().message;
  expect_same(a, *back);

  const BidMessage c = cbba_message();
  const auto cb = encode(c);
  EXPECT_EQ(cb.size(), 6u + 2 + 4 * 4 + 2 * 8);
  auto cback = decode(cb, kLimits);
  ASSERT_TRUE(cback.ok()) << cback.error().message;
  expect_same(c, *cback);
}

void expect_rejected(const std::vector<uint8_t>& bytes, const std::string& reason) {
  auto r = decode(bytes, kLimits);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(reason), std::string::npos) << r.error().message;
}

void set_f32(std::vector<uint8_t>& b, size_t at, float v) { std::memcpy(&b[at], &v, 4); }

TEST(BidMessage, RejectsMalformedInputWithAReason) {
  const auto good = encode(acbba_message());
  expect_rejected({}, "truncated header");
  expect_rejected(std::vector<uint8_t>(good.begin(), good.end() - 1), "truncated entries");
  auto longer = good;
  longer.push_back(0);
  expect_rejected(longer, "trailing bytes");
  auto magic = good;
  magic[0] = 0x00;
  expect_rejected(magic, "bad magic");
  auto kind = good;
  kind[1] = 9;
  expect_rejected(kind, "unknown kind");
  auto sender = good;
  sender[2] = 4;
  expect_rejected(sender, "sender 4 out of range");
  auto task = good;
  task[6] = 10;
  expect_rejected(task, "task 10 out of range");
  auto winner = good;
  winner[8] = 5;
  expect_rejected(winner, "winner 5 out of range");
  auto dup = good;
  dup[18] = 3;  // second entry names task 3 again
  expect_rejected(dup, "duplicate task 3");
  auto nan = good;
  set_f32(nan, 10, std::numeric_limits<float>::quiet_NaN());
  expect_rejected(nan, "non-finite bid");
  auto inf = good;
  set_f32(inf, 10, std::numeric_limits<float>::infinity());
  expect_rejected(inf, "non-finite bid");
  auto negative = good;
  set_f32(negative, 10, -1.0f);
  expect_rejected(negative, "inconsistent");
  auto empty_with_bid = good;
  set_f32(empty_with_bid, 22, 0.5f);  // entry 1 has no winner but a bid
  expect_rejected(empty_with_bid, "inconsistent");
  auto count = good;
  count[4] = 11;
  expect_rejected(count, "11 entries for 10 tasks");

  auto c = encode(cbba_message());
  auto stamps = c;
  stamps[6] = 3;
  expect_rejected(stamps, "timestamp count 3");
  auto stamp_nan = c;
  set_f32(stamp_nan, 8, std::numeric_limits<float>::quiet_NaN());
  expect_rejected(stamp_nan, "timestamp of agent 0");
}

// Random and mutated bytes never crash; whatever is accepted re-encodes to the same bytes.
TEST(BidMessage, SurvivesRandomAndMutatedBytes) {
  Rng rng(42);
  const std::vector<std::vector<uint8_t>> seeds{encode(acbba_message()), encode(cbba_message())};
  int accepted = 0;
  for (int iter = 0; iter < 200000; ++iter) {
    std::vector<uint8_t> b;
    if (iter % 2 == 0) {
      b.resize(rng.below(64));
      for (auto& x : b) x = static_cast<uint8_t>(rng.next());
      if (!b.empty() && rng.bernoulli(0.5)) b[0] = kBidMagic;
    } else {
      b = seeds[rng.below(2)];
      const int flips = 1 + static_cast<int>(rng.below(4));
      for (int f = 0; f < flips; ++f) {
        switch (rng.below(3)) {
          case 0: b[rng.below(b.size())] ^= static_cast<uint8_t>(1u << rng.below(8)); break;
          case 1:
            if (!b.empty()) b.resize(rng.below(b.size()));
            break;
          default: b.push_back(static_cast<uint8_t>(rng.next())); break;
        }
        if (b.empty()) break;
      }
    }
    auto r = decode(b, kLimits);
    if (r.ok()) {
      ++accepted;
      EXPECT_EQ(encode(*r), b);
    }
  }
  EXPECT_GT(accepted, 0);  // some mutations (e.g. of a bid's low bits) stay valid
}

}  // namespace
}  // namespace tacc::agent
