#include "agent/scenario/scenario_family.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "agent/scenario/scenario.hpp"

namespace tacc::agent {
namespace {

const std::string kShipped = std::string(TACC_SOURCE_DIR) + "/launch/scenarios/family_general.json";
const std::string kShippedCorrelated =
    std::string(TACC_SOURCE_DIR) + "/launch/scenarios/family_general_correlated.json";

TEST(ScenarioFamily, TheShippedFamilyLoadsAndItsDrawsAreValidScenariosWithinItsRanges) {
  auto f = load_family_file(kShipped);
  ASSERT_TRUE(f.ok()) << f.error().message;
  int smallest = 1000, largest = 0;
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    const idl::Scenario s = sample_family(*f, seed);
    auto resolved = resolve_scenario(s, seed);
    ASSERT_TRUE(resolved.ok()) << "seed " << seed << ": " << resolved.error().message;
    const int n = resolved->num_agents(), m = resolved->num_tasks();
    smallest = std::min(smallest, n);
    largest = std::max(largest, n);
    EXPECT_GE(n, 10);
    EXPECT_LE(n, 60);
    EXPECT_GE(m, n - 1);  // round(n * [1, 3])
    EXPECT_LE(m, 3 * n + 1);
    EXPECT_GE(resolved->side_m, 3500);
    EXPECT_LE(resolved->side_m, 8500);
    EXPECT_LE(resolved->interference_zones.size(), 5u);
    EXPECT_EQ(resolved->episode_frames, 200 + 10 * n);
    EXPECT_GE(resolved->nodes.compute_frames_max, resolved->nodes.compute_frames_min + 1);
    for (const auto& a : resolved->agents) EXPECT_LE(a.start.y, resolved->side_m / 6 + 1e-9);
  }
  EXPECT_LT(smallest, 20);  // the draws spread over the range
  EXPECT_GT(largest, 50);
}

TEST(ScenarioFamily, ADrawIsDeterministicInTheSeedAndDiffersBetweenSeeds) {
  auto f = load_family_file(kShipped);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(sample_family(*f, 7).SerializeAsString(), sample_family(*f, 7).SerializeAsString());
  EXPECT_NE(sample_family(*f, 7).SerializeAsString(), sample_family(*f, 8).SerializeAsString());
}

// Ranks of xs (0 .. n-1; the draws here have no ties that matter), for a rank correlation.
std::vector<double> ranks(const std::vector<double>& xs) {
  std::vector<int> order(xs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return xs[a] < xs[b]; });
  std::vector<double> r(xs.size());
  for (size_t i = 0; i < order.size(); ++i) r[order[i]] = static_cast<double>(i);
  return r;
}

double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  const auto ra = ranks(a), rb = ranks(b);
  const double n = static_cast<double>(a.size()), mean = (n - 1) / 2;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - mean) * (rb[i] - mean);
    saa += (ra[i] - mean) * (ra[i] - mean);
    sbb += (rb[i] - mean) * (rb[i] - mean);
  }
  return sab / std::sqrt(saa * sbb);
}

struct LossSample {
  std::vector<double> exponent, shadowing, outage, zones, obstacles, agents, slots;
  int all_harsh = 0;  // draws with exponent, shadowing and outage all in their harsher fifth
};

LossSample draw_many(const idl::ScenarioFamily& f, int count) {
  LossSample out;
  auto share = [](double v, const idl::RealRange& r) {
    return (v - r.min()) / (r.max() - r.min());
  };
  for (uint64_t seed = 1; seed <= static_cast<uint64_t>(count); ++seed) {
    const idl::Scenario s = sample_family(f, seed);
    const auto& ch = s.channel();
    EXPECT_GE(ch.path_loss_exponent(), f.path_loss_exponent().min());
    EXPECT_LE(ch.path_loss_exponent(), f.path_loss_exponent().max());
    EXPECT_GE(ch.outage().p_good_to_bad(), f.outage_p_good_to_bad().min());
    EXPECT_LE(ch.outage().p_good_to_bad(), f.outage_p_good_to_bad().max());
    EXPECT_LE(s.map().interference_zones_size(), static_cast<int>(f.interference_zones().max()));
    EXPECT_LE(s.map().obstacles_size(), static_cast<int>(f.obstacles().max()));
    for (const auto& z : s.map().interference_zones()) {
      EXPECT_GE(z.noise_rise_db(), f.zone_noise_rise_db().min());
      EXPECT_LE(z.noise_rise_db(), f.zone_noise_rise_db().max());
    }
    out.exponent.push_back(ch.path_loss_exponent());
    out.shadowing.push_back(ch.shadowing_sigma_db());
    out.outage.push_back(ch.outage().p_good_to_bad());
    out.zones.push_back(s.map().interference_zones_size());
    out.obstacles.push_back(s.map().obstacles_size());
    out.agents.push_back(s.agents_size());
    out.slots.push_back(ch.slots_per_frame());
    out.all_harsh += share(ch.path_loss_exponent(), f.path_loss_exponent()) > 0.8 &&
                     share(ch.shadowing_sigma_db(), f.shadowing_sigma_db()) > 0.8 &&
                     share(ch.outage().p_good_to_bad(), f.outage_p_good_to_bad()) > 0.8;
  }
  return out;
}

TEST(ScenarioFamily, WithoutACorrelationTheLossParametersAreDrawnOnTheirOwn) {
  auto f = load_family_file(kShipped);
  ASSERT_TRUE(f.ok());
  ASSERT_EQ(f->channel_correlation(), 0.0);
  const LossSample d = draw_many(*f, 600);
  EXPECT_LT(std::abs(spearman(d.exponent, d.shadowing)), 0.12);
  EXPECT_LT(std::abs(spearman(d.exponent, d.outage)), 0.12);
  EXPECT_LT(d.all_harsh, 15);  // expected 600 / 125 = 4.8
  // The draws of a family without the field are those made before it existed (the values of
  // the sampler before channel_correlation, to 17 digits; its whole draws for seeds 7 and 900026
  // serialised the same as this one's).
  const idl::Scenario s = sample_family(*f, 7);
  EXPECT_EQ(s.agents_size(), 30);
  EXPECT_DOUBLE_EQ(s.channel().path_loss_exponent(), 2.0119177606227181);
  EXPECT_DOUBLE_EQ(s.channel().shadowing_sigma_db(), 8.1484975064912675);
  EXPECT_DOUBLE_EQ(s.channel().outage().p_good_to_bad(), 0.012435417900792436);
  EXPECT_EQ(s.map().interference_zones_size(), 0);
  EXPECT_EQ(s.map().obstacles_size(), 6);
  EXPECT_EQ(s.channel().slots_per_frame(), 58u);
}

TEST(ScenarioFamily, ACorrelationMovesTheLossParametersTogetherAndLeavesTheRestAlone) {
  auto f = load_family_file(kShipped);
  ASSERT_TRUE(f.ok());
  f->set_channel_correlation(0.8);
  ASSERT_TRUE(check_family(*f).ok());
  const LossSample d = draw_many(*f, 600);
  // The normal-score correlation 0.8 is a rank correlation of (6 / pi) asin(0.4) = 0.79.
  EXPECT_GT(spearman(d.exponent, d.shadowing), 0.7);
  EXPECT_GT(spearman(d.exponent, d.outage), 0.7);
  EXPECT_GT(spearman(d.zones, d.obstacles), 0.5);  // integer counts: ties lower it
  EXPECT_GT(d.all_harsh, 35);  // expected 1 in 10 draws, 60 (independent: 1 in 125, 4.8)
  // Each parameter stays uniform over its range: its mean share is near 1/2.
  const double mean_exponent =
      std::accumulate(d.exponent.begin(), d.exponent.end(), 0.0) / d.exponent.size();
  const double mid = (f->path_loss_exponent().min() + f->path_loss_exponent().max()) / 2;
  // Uniform, not only centred: each tenth of the range holds 60 of the 600 draws, give or take
  // 3.5 standard deviations (sd 7.3).
  std::array<int, 10> tenths{};
  for (double e : d.exponent) {
    const double share = (e - f->path_loss_exponent().min()) /
                         (f->path_loss_exponent().max() - f->path_loss_exponent().min());
    ++tenths[std::min(9, static_cast<int>(share * 10))];
  }
  for (int t = 0; t < 10; ++t) {
    EXPECT_GE(tenths[t], 34) << "tenth " << t;
    EXPECT_LE(tenths[t], 86) << "tenth " << t;
  }
  EXPECT_NEAR(mean_exponent, mid,
              0.04 * (f->path_loss_exponent().max() - f->path_loss_exponent().min()));
  // The swarm and the slots do not follow the channel's loss.
  EXPECT_LT(std::abs(spearman(d.exponent, d.agents)), 0.12);
  EXPECT_LT(std::abs(spearman(d.exponent, d.slots)), 0.12);
  // Still deterministic in the seed, and the draws differ from the uncorrelated family's.
  EXPECT_EQ(sample_family(*f, 7).SerializeAsString(), sample_family(*f, 7).SerializeAsString());
  auto plain = load_family_file(kShipped);
  EXPECT_NE(sample_family(*f, 7).channel().path_loss_exponent(),
            sample_family(*plain, 7).channel().path_loss_exponent());
  // Fully correlated: every loss parameter sits at the same share of its range.
  f->set_channel_correlation(1.0);
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const auto& ch = sample_family(*f, seed).channel();
    const double a = (ch.path_loss_exponent() - f->path_loss_exponent().min()) /
                     (f->path_loss_exponent().max() - f->path_loss_exponent().min());
    const double b = (ch.shadowing_sigma_db() - f->shadowing_sigma_db().min()) /
                     (f->shadowing_sigma_db().max() - f->shadowing_sigma_db().min());
    EXPECT_NEAR(a, b, 1e-9) << "seed " << seed;
  }
}

TEST(ScenarioFamily, TheShippedCorrelatedFamilyIsTheGeneralOneWithItsLossParametersMovingTogether) {
  auto f = load_family_file(kShippedCorrelated);
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_EQ(f->channel_correlation(), 0.8);
  auto plain = load_family_file(kShipped);
  ASSERT_TRUE(plain.ok());
  // The same ranges as family_general.json: only the name and the correlation differ.
  idl::ScenarioFamily same = *f;
  same.set_name(plain->name());
  same.set_channel_correlation(0);
  EXPECT_EQ(same.SerializeAsString(), plain->SerializeAsString());
  for (uint64_t seed = 1; seed <= 30; ++seed) {
    auto resolved = resolve_scenario(sample_family(*f, seed), seed);
    ASSERT_TRUE(resolved.ok()) << "seed " << seed << ": " << resolved.error().message;
  }
}

TEST(ScenarioFamily, BadFamiliesAreRefusedNamingEveryBadField) {
  auto err = [](const std::string& json) {
    auto f = parse_family_json(json);
    EXPECT_FALSE(f.ok()) << json;
    return f.ok() ? std::string() : f.error().message;
  };
  const std::string e =
      err(R"({"agents": {"min": 30, "max": 80}, "side_m": {"min": 9, "max": 5}})");
  EXPECT_NE(e.find("agents: max 80 must be in [2, 64]"), std::string::npos) << e;
  EXPECT_NE(e.find("side_m: min 9 must be in [500, 50000]"), std::string::npos) << e;
  EXPECT_NE(e.find("side_m: min 9 is above max 5"), std::string::npos) << e;
  // Every range is required (min 0 is below the agents' and the map's bounds).
  EXPECT_NE(err("{}").find("agents: min 0"), std::string::npos);
  auto with_correlation = [](const std::string& value) {
    return R"({"agents": {"min": 2, "max": 2}, "tasks_per_agent": {"min": 1, "max": 1},
      "side_m": {"min": 1000, "max": 1000}, "path_loss_exponent": {"min": 2, "max": 2},
      "zone_radius_share": {"min": 0.1, "max": 0.1}, "obstacle_size_share": {"min": 0.1, "max": 0.1},
      "compute_frames_min": {"min": 1, "max": 1}, "slots_per_frame": {"min": 64, "max": 64},
      "queue_capacity": {"min": 4, "max": 4}, "episode_frames_base": 100,
      "channel_correlation": )" +
           value + "}";
  };
  EXPECT_TRUE(parse_family_json(with_correlation("0.5")).ok())
      << parse_family_json(with_correlation("0.5")).error().message;
  EXPECT_NE(err(with_correlation("1.5")).find("channel_correlation: 1.5 must be in [0, 1]"),
            std::string::npos);
  EXPECT_NE(err(with_correlation("-0.1")).find("channel_correlation: -0.1 must be in [0, 1]"),
            std::string::npos);
  EXPECT_NE(err(with_correlation("\"NaN\"")).find("channel_correlation: nan must be in [0, 1]"),
            std::string::npos);
  EXPECT_NE(err(R"({"agnets": {"min": 2}})").find("invalid family JSON"), std::string::npos);
  EXPECT_NE(err(R"({"name": "a", "name": "b"})").find("duplicate key"), std::string::npos);
  EXPECT_NE(err(std::string(kMaxFamilyFileBytes + 1, ' ')).find("larger than the limit"),
            std::string::npos);
  auto missing = load_family_file("/nonexistent/family.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, Code::kNotFound);
}

}  // namespace
}  // namespace tacc::agent
