#include "agent/scenario/scenario_family.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "agent/common/random.hpp"
#include "agent/common/random_streams.hpp"
#include "agent/scenario/bounded_file.hpp"
#include "agent/scenario/json_keys.hpp"

namespace tacc::agent {

namespace {

constexpr uint32_t kMaxEpisodeFrames = 10000;

class RangeChecker {
 public:
  void check(const char* field, const idl::IntRange& r, uint32_t lo, uint32_t hi) {
    bound(field, "min", r.min(), lo, hi);
    bound(field, "max", r.max(), lo, hi);
    if (r.min() > r.max()) fail(field, "min " + num(r.min()) + " is above max " + num(r.max()));
  }
  void check(const char* field, const idl::RealRange& r, double lo, double hi) {
    bound(field, "min", r.min(), lo, hi);
    bound(field, "max", r.max(), lo, hi);
    if (r.min() > r.max()) fail(field, "min " + num(r.min()) + " is above max " + num(r.max()));
  }
  void check(const char* field, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))  // NaN fails too
      fail(field, num(v) + " must be in [" + num(lo) + ", " + num(hi) + "]");
  }
  void fail(const std::string& field, const std::string& why) {
    problems_ += (problems_.empty() ? "" : "\n") + field + ": " + why;
  }
  Status status() const {
    if (problems_.empty()) return {};
    return Error::invalid_argument(problems_);
  }

 private:
  template <typename T>
  static std::string num(T v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }
  template <typename T>
  void bound(const char* field, const char* end, T v, T lo, T hi) {
    if (!(v >= lo && v <= hi))  // NaN fails too
      fail(field, std::string(end) + " " + num(v) + " must be in [" + num(lo) + ", " + num(hi) +
                      "]");
  }
  std::string problems_;
};

double draw(Rng& rng, const idl::RealRange& r) { return rng.uniform(r.min(), r.max()); }
uint32_t draw(Rng& rng, const idl::IntRange& r) {
  return r.min() + static_cast<uint32_t>(rng.below(uint64_t{r.max()} - r.min() + 1));
}
double or_default(double v, double d) { return v > 0 ? v : d; }

// The loss parameters' draws (idl/scenario_family.proto channel_correlation). With no
// correlation they come from the family's stream in its order, as before the field existed, so
// that every earlier family draws the same scenarios; with one, from a stream of their own, each
// through the Gaussian copula with the scenario's shared factor.
class LossDraws {
 public:
  LossDraws(Rng& family_stream, uint64_t seed, double correlation)
      : family_(family_stream),
        own_(Rng::stream(seed, {streams::kScenarioFamily, kLossStream})),
        shared_weight_(std::sqrt(correlation)),
        own_weight_(std::sqrt(1.0 - correlation)),
        correlated_(correlation > 0) {
    if (correlated_) factor_ = normal();
  }
  double operator()(const idl::RealRange& r) {
    if (!correlated_) return draw(family_, r);
    return std::min(r.max(), r.min() + (r.max() - r.min()) * quantile());
  }
  uint32_t operator()(const idl::IntRange& r) {
    if (!correlated_) return draw(family_, r);
    const uint64_t span = uint64_t{r.max()} - r.min() + 1;
    const auto k = static_cast<uint64_t>(quantile() * static_cast<double>(span));
    return r.min() + static_cast<uint32_t>(std::min(k, span - 1));
  }

 private:
  static constexpr uint64_t kLossStream = 1;
  // Box-Muller (one of the pair), from the stream of its own.
  double normal() {
    const double radius = std::sqrt(-2.0 * std::log(1.0 - own_.uniform()));
    return radius * std::cos(2.0 * std::numbers::pi * own_.uniform());
  }
  // Phi(sqrt(rho) z0 + sqrt(1 - rho) z): uniform in [0, 1], correlated through z0.
  double quantile() {
    const double z = shared_weight_ * factor_ + own_weight_ * normal();
    return 0.5 * std::erfc(-z / std::numbers::sqrt2);
  }
  Rng& family_;
  Rng own_;
  double shared_weight_, own_weight_;
  bool correlated_;
  double factor_ = 0.0;
};

idl::Vec2 point(double x, double y) {
  idl::Vec2 v;
  v.set_x(x);
  v.set_y(y);
  return v;
}

idl::Region region(double x0, double y0, double x1, double y1) {
  idl::Region r;
  *r.mutable_min() = point(x0, y0);
  *r.mutable_max() = point(x1, y1);
  return r;
}

}  // namespace

Result<idl::ScenarioFamily> parse_family_json(const std::string& json) {
  if (json.size() > kMaxFamilyFileBytes)
    return Error::invalid_argument("family JSON larger than the limit of " +
                                   std::to_string(kMaxFamilyFileBytes) + " bytes");
  idl::ScenarioFamily f;
  if (auto st = parse_json_strictly(json, &f, "family"); !st) return st.error();
  if (auto st = check_family(f); !st)
    return Error::invalid_argument("invalid family:\n" + st.error().message);
  return f;
}

Result<idl::ScenarioFamily> load_family_file(const std::string& path) {
  auto text = read_bounded_file(path, kMaxFamilyFileBytes, "family");
  if (!text) return text.error();
  auto parsed = parse_family_json(*text);
  if (!parsed) return parsed.error().with_context(path);
  return parsed;
}

Status check_family(const idl::ScenarioFamily& f) {
  RangeChecker c;
  c.check("agents", f.agents(), 2u, 64u);
  c.check("tasks_per_agent", f.tasks_per_agent(), 0.1, 10.0);
  c.check("side_m", f.side_m(), 500.0, 50000.0);
  c.check("path_loss_exponent", f.path_loss_exponent(), 1.5, 5.0);
  c.check("shadowing_sigma_db", f.shadowing_sigma_db(), 0.0, 20.0);
  c.check("outage_p_good_to_bad", f.outage_p_good_to_bad(), 0.0, 0.2);
  c.check("interference_zones", f.interference_zones(), 0u, 16u);
  c.check("zone_radius_share", f.zone_radius_share(), 0.01, 0.5);
  c.check("zone_noise_rise_db", f.zone_noise_rise_db(), 0.0, 40.0);
  c.check("obstacles", f.obstacles(), 0u, 16u);
  c.check("obstacle_size_share", f.obstacle_size_share(), 0.02, 0.4);
  c.check("compute_frames_min", f.compute_frames_min(), 1u, 20u);
  c.check("compute_frames_span", f.compute_frames_span(), 0u, 20u);
  c.check("slots_per_frame", f.slots_per_frame(), 8u, 256u);
  c.check("queue_capacity", f.queue_capacity(), 1u, 64u);
  const double per_agent = f.episode_frames_per_agent();
  if (!(per_agent >= 0 && per_agent <= 1000))
    c.fail("episode_frames_per_agent", "must be in [0, 1000]");
  else if (f.episode_frames_base() + per_agent * f.agents().max() > kMaxEpisodeFrames ||
           f.episode_frames_base() + per_agent * f.agents().min() < 1)
    c.fail("episode_frames_base", "episodes must last 1 to " + std::to_string(kMaxEpisodeFrames) +
                                      " frames for every swarm size");
  if (!(f.speed_mps() >= 0 && f.speed_mps() <= 1000)) c.fail("speed_mps", "must be in [0, 1000]");
  if (f.capacity() > 64) c.fail("capacity", "must be at most 64");
  if (!(f.service_time_s() >= 0 && f.service_time_s() <= 1e6))
    c.fail("service_time_s", "must be in [0, 1e6]");
  if (!(f.discount() >= 0 && f.discount() <= 1)) c.fail("discount", "must be in [0, 1]");
  if (f.name().size() > 256) c.fail("name", "at most 256 bytes");
  c.check("channel_correlation", f.channel_correlation(), 0.0, 1.0);
  return c.status();
}

idl::Scenario sample_family(const idl::ScenarioFamily& f, uint64_t seed) {
  Rng rng = Rng::stream(seed, {streams::kScenarioFamily});
  idl::Scenario s;
  s.set_name(f.name().empty() ? "family" : f.name());
  const int n = static_cast<int>(draw(rng, f.agents()));
  const int m = std::max(1, static_cast<int>(std::lround(n * draw(rng, f.tasks_per_agent()))));
  const double side = draw(rng, f.side_m());
  s.mutable_map()->set_side_m(side);
  s.set_discount(or_default(f.discount(), kFamilyDefaultDiscount));
  s.set_episode_frames(static_cast<uint32_t>(
      std::lround(f.episode_frames_base() + f.episode_frames_per_agent() * n)));
  s.set_seed(seed);

  LossDraws loss(rng, seed, f.channel_correlation());
  auto* ch = s.mutable_channel();
  ch->set_path_loss_exponent(loss(f.path_loss_exponent()));
  ch->set_shadowing_sigma_db(loss(f.shadowing_sigma_db()));
  ch->mutable_outage()->set_p_good_to_bad(loss(f.outage_p_good_to_bad()));
  ch->set_slots_per_frame(draw(rng, f.slots_per_frame()));
  ch->set_queue_capacity(draw(rng, f.queue_capacity()));
  auto* nodes = s.mutable_nodes();
  nodes->set_compute_frames_min(draw(rng, f.compute_frames_min()));
  nodes->set_compute_frames_max(nodes->compute_frames_min() + draw(rng, f.compute_frames_span()));

  const double strip = side / 6;  // the agents' start strip along the south edge
  const int zones = static_cast<int>(loss(f.interference_zones()));
  for (int z = 0; z < zones; ++z) {
    auto* zone = s.mutable_map()->add_interference_zones();
    *zone->mutable_center() = point(rng.uniform(0, side), rng.uniform(0, side));
    zone->set_radius_m(side * loss(f.zone_radius_share()));
    zone->set_noise_rise_db(loss(f.zone_noise_rise_db()));
  }
  const int obstacles = static_cast<int>(loss(f.obstacles()));
  for (int o = 0; o < obstacles; ++o) {
    // A convex quadrilateral around a centre north of the strip, each corner jittered.
    const double w = side * loss(f.obstacle_size_share());
    const double cx = rng.uniform(w / 2, side - w / 2);
    const double cy = rng.uniform(std::min(strip + w / 2, side - w / 2), side - w / 2);
    auto* poly = s.mutable_map()->add_obstacles();
    const double corner[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (const auto& c : corner) {
      const double jitter = 0.5 + 0.5 * rng.uniform();  // keeps the corners in order
      *poly->add_vertices() = point(cx + c[0] * jitter * w / 2, cy + c[1] * jitter * w / 2);
    }
  }
  const double speed = or_default(f.speed_mps(), kFamilyDefaultSpeedMps);
  const uint32_t capacity = f.capacity() > 0 ? f.capacity() : kFamilyDefaultCapacity;
  for (int a = 0; a < n; ++a) {
    auto* agent = s.add_agents();
    agent->set_id(static_cast<uint32_t>(a));
    *agent->mutable_start()->mutable_region() = region(0, 0, side, strip);
    agent->set_speed_mps(speed);
    agent->set_capacity(capacity);
  }
  const double service = f.service_time_s() > 0 ? f.service_time_s() : kFamilyDefaultServiceTimeS;
  for (int t = 0; t < m; ++t) {
    auto* task = s.add_tasks();
    task->set_id(static_cast<uint32_t>(t));
    *task->mutable_position()->mutable_region() = region(0, strip, side, side);
    task->mutable_reward()->set_base_reward(1.0);
    task->mutable_reward()->set_distance_scale_m(1000.0);
    task->set_service_time_s(service);
  }
  return s;
}

}  // namespace tacc::agent
