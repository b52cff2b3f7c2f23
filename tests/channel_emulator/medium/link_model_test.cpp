#include "channel_emulator/medium/link_model.hpp"

#include <gtest/gtest.h>

#include "channel_emulator/medium/geometry.hpp"

namespace tacc::channel {
namespace {

agent::Scenario line(std::vector<double> xs) {
  agent::Scenario s;
  s.side_m = 20000;
  s.channel.shadowing_sigma_db = 0;
  s.channel.outage.p_good_to_bad = 0;
  for (size_t i = 0; i < xs.size(); ++i)
    s.agents.push_back({static_cast<int>(i), {xs[i], 100}, 10, 1});
  return s;
}

TEST(Geometry, SegmentsAndPolygons) {
  EXPECT_TRUE(segments_intersect({0, 0}, {2, 2}, {0, 2}, {2, 0}));
  EXPECT_FALSE(segments_intersect({0, 0}, {1, 1}, {2, 0}, {3, 1}));
  EXPECT_TRUE(segments_intersect({0, 0}, {2, 0}, {1, 0}, {3, 0}));  // collinear overlap
  const std::vector<Vec2> square{{1, 1}, {2, 1}, {2, 2}, {1, 2}};
  EXPECT_TRUE(point_in_polygon({1.5, 1.5}, square));
  EXPECT_FALSE(point_in_polygon({0.5, 1.5}, square));
  EXPECT_TRUE(segment_crosses_polygon({0, 1.5}, {3, 1.5}, square));
  EXPECT_FALSE(segment_crosses_polygon({0, 0.5}, {3, 0.5}, square));
  EXPECT_TRUE(segment_crosses_polygon({1.2, 1.2}, {1.8, 1.8}, square));  // inside
}

TEST(LinkModel, NothingBeyondRange) {
  auto s = line({0, 4000, 6000});
  s.channel.range_m = 5000;
  LinkModel m(s, 1, 0);
  EXPECT_TRUE(m.in_range(0, 1));
  EXPECT_FALSE(m.in_range(0, 2));
  EXPECT_EQ(m.packet_error_rate(0, 2, 1000), 1.0);
  for (int f = 1; f <= 100; ++f) EXPECT_FALSE(m.delivered(0, 2, f, 0, 1000));
}

TEST(LinkModel, PerIsMonotoneInDistanceAndLength) {
  std::vector<double> xs;
  for (int i = 0; i <= 40; ++i) xs.push_back(200.0 * i);
  auto s = line(xs);
  s.channel.range_m = 1e9;
  LinkModel m(s, 1, 0);
  double prev = 0.0;
  for (int i = 1; i <= 40; ++i) {
    const double per = m.packet_error_rate(0, i, 2000);
    EXPECT_GE(per, prev) << "at " << 200 * i << " m";
    prev = per;
  }
  EXPECT_LT(m.packet_error_rate(0, 5, 2000), 1e-6);   // 1 km: clean
  EXPECT_GT(m.packet_error_rate(0, 40, 2000), 0.99);  // 8 km: gone
  EXPECT_LE(m.packet_error_rate(0, 25, 1000), m.packet_error_rate(0, 25, 8000));
}

TEST(LinkModel, ObstacleAndInterferenceCostSnr) {
  auto s = line({0, 2000, 4000});
  LinkModel clear(s, 1, 0);
  s.obstacles.push_back({{900, 0}, {1100, 0}, {1100, 300}, {900, 300}});
  s.interference_zones.push_back({{4000, 100}, 100, 12});
  LinkModel m(s, 1, 0);
  EXPECT_TRUE(m.occluded(0, 1));
  EXPECT_FALSE(m.occluded(1, 2));
  EXPECT_NEAR(clear.snr_db(0, 1) - m.snr_db(0, 1), s.channel.obstacle_loss_db, 1e-9);
  EXPECT_NEAR(clear.snr_db(1, 2) - m.snr_db(1, 2), 12.0, 1e-9);  // receiver 2 is in the zone
  EXPECT_NEAR(clear.snr_db(2, 1), m.snr_db(2, 1), 1e-9);         // receiver 1 is not
}

TEST(LinkModel, SeededReproducibleAndOrderIndependent) {
  auto s = line({0, 3000, 4500, 5200});
  s.channel.shadowing_sigma_db = 6;
  s.channel.outage = {0.05, 0.3, 1.0};
  auto trace = [&](uint64_t seed, bool reverse) {
    LinkModel m(s, seed, 0);
    std::vector<int> out(4 * 4 * 200);
    for (int k = 0; k < 4 * 4 * 200; ++k) {
      const int idx = reverse ? 4 * 4 * 200 - 1 - k : k;
      const int f = 1 + idx / 16, tx = (idx / 4) % 4, rx = idx % 4;
      out[idx] = tx != rx && m.delivered(tx, rx, f, 0, 4000);
    }
    return out;
  };
  EXPECT_EQ(trace(3, false), trace(3, false));
  EXPECT_EQ(trace(3, false), trace(3, true));  // queried backwards: the same outcomes
  EXPECT_NE(trace(3, false), trace(4, false));
}

TEST(LinkModel, GilbertElliottOutagesHaveTheirStationaryShare) {
  auto s = line({0, 100});
  s.channel.outage = {0.02, 0.18, 1.0};  // bad 10% of the time
  LinkModel m(s, 9, 0);
  int bad = 0, delivered = 0;
  for (int f = 1; f <= 50000; ++f) {
    bad += m.outage(0, 1, f);
    delivered += m.delivered(0, 1, f, 0, 1000);
  }
  EXPECT_NEAR(bad / 50000.0, 0.1, 0.02);        // 50k frames, ~2000 sojourns
  EXPECT_NEAR(delivered / 50000.0, 0.9, 0.02);  // 100 m: no PER, only outages
}

}  // namespace
}  // namespace tacc::channel
