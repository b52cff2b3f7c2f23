#include "agent/scenario/scenario.hpp"

#include <google/protobuf/util/json_util.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <tuple>

#include "agent/common/json_output.hpp"
#include "agent/common/random.hpp"

namespace tacc::agent {

double distance(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

const char* to_string(NodeKind k) {
  switch (k) {
    case NodeKind::kProcess: return "process";
    case NodeKind::kVirtual: return "virtual";
    case NodeKind::kRemote: return "remote";
  }
  return "?";
}

namespace {

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// Collects "field: problem" lines.
class Checker {
 public:
  void fail(const std::string& field, const std::string& what) {
    errors_ += (errors_.empty() ? "" : "\n") + field + ": " + what;
  }
  void positive(const std::string& field, double v) {
    if (!std::isfinite(v) || v <= 0) fail(field, "must be > 0, got " + num(v));
  }
  void non_negative(const std::string& field, double v) {
    if (!std::isfinite(v) || v < 0) fail(field, "must be >= 0, got " + num(v));
  }
  void in_map(const std::string& field, const idl::Vec2& p, double side) {
    if (!std::isfinite(p.x()) || p.x() < 0 || p.x() > side)
      fail(field + ".x", "must be within the map [0, " + num(side) + "], got " + num(p.x()));
    if (!std::isfinite(p.y()) || p.y() < 0 || p.y() > side)
      fail(field + ".y", "must be within the map [0, " + num(side) + "], got " + num(p.y()));
  }
  void placement(const std::string& field, const idl::Placement& pl, double side) {
    switch (pl.kind_case()) {
      case idl::Placement::kFixed: in_map(field + ".fixed", pl.fixed(), side); break;
      case idl::Placement::kRegion:
        in_map(field + ".region.min", pl.region().min(), side);
        in_map(field + ".region.max", pl.region().max(), side);
        if (pl.region().min().x() > pl.region().max().x() ||
            pl.region().min().y() > pl.region().max().y())
          fail(field + ".region", "min must not exceed max");
        break;
      default: fail(field, "must set fixed or region");
    }
  }
  bool ok() const { return errors_.empty(); }
  const std::string& errors() const { return errors_; }

 private:
  std::string errors_;
};

Vec2 draw(const idl::Placement& pl, Rng rng) {
  if (pl.kind_case() == idl::Placement::kFixed) return {pl.fixed().x(), pl.fixed().y()};
  const auto& r = pl.region();
  const double x = rng.uniform(r.min().x(), r.max().x());
  const double y = rng.uniform(r.min().y(), r.max().y());
  return {x, y};
}

// Stream keys for placement draws: adding a task never moves an agent or another task.
constexpr uint64_t kAgentStartKey = 0xA6E27;
constexpr uint64_t kTaskPositionKey = 0x7A5C;

idl::Vec2 to_proto(Vec2 v) {
  idl::Vec2 p;
  p.set_x(v.x);
  p.set_y(v.y);
  return p;
}

}  // namespace

Result<idl::Scenario> parse_scenario_json(const std::string& json) {
  idl::Scenario s;
  google::protobuf::util::JsonParseOptions opts;
  opts.ignore_unknown_fields = false;
  auto st = google::protobuf::util::JsonStringToMessage(json, &s, opts);
  if (!st.ok())
    return Error::invalid_argument("invalid scenario JSON: " + std::string(st.message()));
  return s;
}

Result<idl::Scenario> load_scenario_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error::not_found(path + ": cannot open scenario file");
  std::stringstream buf;
  buf << in.rdbuf();
  auto parsed = parse_scenario_json(buf.str());
  if (!parsed) return parsed.error().with_context(path);
  return parsed;
}

Status validate_scenario(const idl::Scenario& s) {
  Checker c;
  const double side = s.map().side_m();
  c.positive("map.side_m", side);
  const bool side_ok = std::isfinite(side) && side > 0;
  for (int i = 0; i < s.map().obstacles_size(); ++i) {
    const auto& poly = s.map().obstacles(i);
    const std::string f = "map.obstacles[" + std::to_string(i) + "]";
    if (poly.vertices_size() < 3)
      c.fail(f + ".vertices",
             "must have >= 3 vertices, got " + std::to_string(poly.vertices_size()));
    if (side_ok)
      for (int v = 0; v < poly.vertices_size(); ++v)
        c.in_map(f + ".vertices[" + std::to_string(v) + "]", poly.vertices(v), side);
  }
  for (int i = 0; i < s.map().interference_zones_size(); ++i) {
    const auto& z = s.map().interference_zones(i);
    const std::string f = "map.interference_zones[" + std::to_string(i) + "]";
    if (side_ok) c.in_map(f + ".center", z.center(), side);
    c.positive(f + ".radius_m", z.radius_m());
    c.non_negative(f + ".noise_rise_db", z.noise_rise_db());
  }

  if (s.agents_size() == 0) c.fail("agents", "must list at least one agent");
  if (s.agents_size() > kMaxAgents)
    c.fail("agents", "at most " + std::to_string(kMaxAgents) + " agents, got " +
                         std::to_string(s.agents_size()));
  for (int i = 0; i < s.agents_size(); ++i) {
    const auto& a = s.agents(i);
    const std::string f = "agents[" + std::to_string(i) + "]";
    if (a.has_id() && a.id() != static_cast<uint32_t>(i))
      c.fail(f + ".id", "must be " + std::to_string(i) + " (ids are dense, in file order), got " +
                            std::to_string(a.id()));
    if (side_ok) c.placement(f + ".start", a.start(), side);
    c.positive(f + ".speed_mps", a.speed_mps());
    if (!a.node().empty() && a.node() != "process" && a.node() != "virtual" && a.node() != "remote")
      c.fail(f + ".node", "must be process, virtual or remote, got '" + a.node() + "'");
    if (a.capacity() < 1 || a.capacity() > static_cast<uint32_t>(kMaxTasks))
      c.fail(f + ".capacity", "must be in [1, " + std::to_string(kMaxTasks) + "], got " +
                                  std::to_string(a.capacity()));
  }

  if (s.tasks_size() > kMaxTasks)
    c.fail("tasks", "at most " + std::to_string(kMaxTasks) + " tasks, got " +
                        std::to_string(s.tasks_size()));
  for (int i = 0; i < s.tasks_size(); ++i) {
    const auto& t = s.tasks(i);
    const std::string f = "tasks[" + std::to_string(i) + "]";
    if (t.has_id() && t.id() != static_cast<uint32_t>(i))
      c.fail(f + ".id", "must be " + std::to_string(i) + " (ids are dense, in file order), got " +
                            std::to_string(t.id()));
    if (side_ok) c.placement(f + ".position", t.position(), side);
    if (t.reward().has_base_reward())
      c.positive(f + ".reward.base_reward", t.reward().base_reward());
    if (t.reward().has_distance_scale_m())
      c.positive(f + ".reward.distance_scale_m", t.reward().distance_scale_m());
    c.non_negative(f + ".service_time_s", t.service_time_s());
    if (t.has_deadline_s()) c.positive(f + ".deadline_s", t.deadline_s());
  }

  if (!std::isfinite(s.discount()) || s.discount() <= 0 || s.discount() > 1)
    c.fail("discount", "must be in (0, 1], got " + num(s.discount()));
  const auto& ch = s.channel();
  if (ch.has_slots_per_frame() && (ch.slots_per_frame() < 1 || ch.slots_per_frame() > 65535))
    c.fail("channel.slots_per_frame",
           "must be in [1, 65535], got " + std::to_string(ch.slots_per_frame()));
  if (ch.has_slot_duration_us()) c.positive("channel.slot_duration_us", ch.slot_duration_us());
  if (ch.has_mtu_bits() && (ch.mtu_bits() < 8 || ch.mtu_bits() > 1'000'000))
    c.fail("channel.mtu_bits", "must be in [8, 1000000], got " + std::to_string(ch.mtu_bits()));
  if (ch.has_queue_capacity() && (ch.queue_capacity() < 1 || ch.queue_capacity() > 1024))
    c.fail("channel.queue_capacity",
           "must be in [1, 1024], got " + std::to_string(ch.queue_capacity()));
  if (ch.has_range_m()) c.positive("channel.range_m", ch.range_m());
  if (ch.has_path_loss_exponent())
    c.positive("channel.path_loss_exponent", ch.path_loss_exponent());
  if (ch.has_shadowing_sigma_db())
    c.non_negative("channel.shadowing_sigma_db", ch.shadowing_sigma_db());
  if (ch.has_obstacle_loss_db()) c.non_negative("channel.obstacle_loss_db", ch.obstacle_loss_db());
  for (auto [name, has, v] :
       {std::tuple{"tx_power_dbm", ch.has_tx_power_dbm(), ch.tx_power_dbm()},
        {"reference_loss_db", ch.has_reference_loss_db(), ch.reference_loss_db()},
        {"noise_floor_dbm", ch.has_noise_floor_dbm(), ch.noise_floor_dbm()}})
    if (has && !std::isfinite(v))
      c.fail(std::string("channel.") + name, "must be finite, got " + num(v));
  const auto& ge = ch.outage();
  for (auto [name, has, v] :
       {std::tuple{"p_good_to_bad", ge.has_p_good_to_bad(), ge.p_good_to_bad()},
        {"p_bad_to_good", ge.has_p_bad_to_good(), ge.p_bad_to_good()},
        {"bad_loss", ge.has_bad_loss(), ge.bad_loss()}})
    if (has && !(v >= 0 && v <= 1))
      c.fail(std::string("channel.outage.") + name, "must be in [0, 1], got " + num(v));
  const auto& np = s.nodes();
  const uint32_t cmin = np.has_compute_frames_min() ? np.compute_frames_min() : 1;
  const uint32_t cmax = np.has_compute_frames_max() ? np.compute_frames_max() : 3;
  if (cmin < 1 || cmin > 10000)
    c.fail("nodes.compute_frames_min", "must be in [1, 10000], got " + std::to_string(cmin));
  if (cmax < cmin || cmax > 10000)
    c.fail("nodes.compute_frames_max",
           "must be in [compute_frames_min, 10000], got " + std::to_string(cmax));
  if (np.has_refresh_rounds() && np.refresh_rounds() > 1'000'000)
    c.fail("nodes.refresh_rounds",
           "must be <= 1000000, got " + std::to_string(np.refresh_rounds()));
  if (s.episode_frames() < 1 || s.episode_frames() > 10'000'000)
    c.fail("episode_frames", "must be in [1, 10000000], got " + std::to_string(s.episode_frames()));

  if (!c.ok()) return Error::invalid_argument(c.errors());
  return {};
}

Result<Scenario> resolve_scenario(const idl::Scenario& s, uint64_t seed) {
  if (auto st = validate_scenario(s); !st) return st.error();
  Scenario r;
  r.name = s.name();
  r.side_m = s.map().side_m();
  for (const auto& poly : s.map().obstacles()) {
    auto& out = r.obstacles.emplace_back();
    for (const auto& v : poly.vertices()) out.push_back({v.x(), v.y()});
  }
  for (const auto& z : s.map().interference_zones())
    r.interference_zones.push_back(
        {{z.center().x(), z.center().y()}, z.radius_m(), z.noise_rise_db()});
  for (int i = 0; i < s.agents_size(); ++i) {
    const auto& a = s.agents(i);
    AgentSpec spec;
    spec.id = i;
    spec.start = draw(a.start(), Rng::stream(seed, {kAgentStartKey, static_cast<uint64_t>(i)}));
    spec.speed_mps = a.speed_mps();
    spec.capacity = static_cast<int>(a.capacity());
    spec.node = a.node() == "virtual"  ? NodeKind::kVirtual
                : a.node() == "remote" ? NodeKind::kRemote
                                       : NodeKind::kProcess;
    r.agents.push_back(spec);
  }
  for (int i = 0; i < s.tasks_size(); ++i) {
    const auto& t = s.tasks(i);
    TaskSpec spec;
    spec.id = i;
    spec.position =
        draw(t.position(), Rng::stream(seed, {kTaskPositionKey, static_cast<uint64_t>(i)}));
    if (t.reward().has_base_reward()) spec.base_reward = t.reward().base_reward();
    if (t.reward().has_distance_scale_m()) spec.distance_scale_m = t.reward().distance_scale_m();
    spec.service_time_s = t.service_time_s();
    if (t.has_deadline_s()) spec.deadline_s = t.deadline_s();
    r.tasks.push_back(spec);
  }
  r.discount = s.discount();
  if (s.channel().has_slots_per_frame()) r.channel.slots_per_frame = s.channel().slots_per_frame();
  if (s.channel().has_slot_duration_us())
    r.channel.slot_duration_us = s.channel().slot_duration_us();
  if (s.channel().has_mtu_bits()) r.channel.mtu_bits = s.channel().mtu_bits();
  const auto& ch = s.channel();
  auto& rc = r.channel;
  if (ch.has_queue_capacity()) rc.queue_capacity = ch.queue_capacity();
  if (ch.has_range_m()) rc.range_m = ch.range_m();
  if (ch.has_tx_power_dbm()) rc.tx_power_dbm = ch.tx_power_dbm();
  if (ch.has_reference_loss_db()) rc.reference_loss_db = ch.reference_loss_db();
  if (ch.has_path_loss_exponent()) rc.path_loss_exponent = ch.path_loss_exponent();
  if (ch.has_shadowing_sigma_db()) rc.shadowing_sigma_db = ch.shadowing_sigma_db();
  if (ch.has_noise_floor_dbm()) rc.noise_floor_dbm = ch.noise_floor_dbm();
  if (ch.has_obstacle_loss_db()) rc.obstacle_loss_db = ch.obstacle_loss_db();
  if (ch.outage().has_p_good_to_bad()) rc.outage.p_good_to_bad = ch.outage().p_good_to_bad();
  if (ch.outage().has_p_bad_to_good()) rc.outage.p_bad_to_good = ch.outage().p_bad_to_good();
  if (ch.outage().has_bad_loss()) rc.outage.bad_loss = ch.outage().bad_loss();
  if (s.nodes().has_compute_frames_min())
    r.nodes.compute_frames_min = s.nodes().compute_frames_min();
  if (s.nodes().has_compute_frames_max())
    r.nodes.compute_frames_max = s.nodes().compute_frames_max();
  if (s.nodes().has_refresh_rounds()) r.nodes.refresh_rounds = s.nodes().refresh_rounds();
  r.episode_frames = static_cast<int>(s.episode_frames());
  r.seed = seed;
  return r;
}

idl::Scenario to_proto(const Scenario& r) {
  idl::Scenario s;
  s.set_name(r.name);
  s.mutable_map()->set_side_m(r.side_m);
  for (const auto& poly : r.obstacles) {
    auto* p = s.mutable_map()->add_obstacles();
    for (auto v : poly) *p->add_vertices() = to_proto(v);
  }
  for (const auto& z : r.interference_zones) {
    auto* p = s.mutable_map()->add_interference_zones();
    *p->mutable_center() = to_proto(z.center);
    p->set_radius_m(z.radius_m);
    p->set_noise_rise_db(z.noise_rise_db);
  }
  for (const auto& a : r.agents) {
    auto* p = s.add_agents();
    p->set_id(a.id);
    *p->mutable_start()->mutable_fixed() = to_proto(a.start);
    p->set_speed_mps(a.speed_mps);
    p->set_capacity(a.capacity);
    p->set_node(to_string(a.node));
  }
  for (const auto& t : r.tasks) {
    auto* p = s.add_tasks();
    p->set_id(t.id);
    *p->mutable_position()->mutable_fixed() = to_proto(t.position);
    p->mutable_reward()->set_base_reward(t.base_reward);
    p->mutable_reward()->set_distance_scale_m(t.distance_scale_m);
    p->set_service_time_s(t.service_time_s);
    if (t.deadline_s) p->set_deadline_s(*t.deadline_s);
  }
  s.set_discount(r.discount);
  s.mutable_channel()->set_slots_per_frame(r.channel.slots_per_frame);
  s.mutable_channel()->set_slot_duration_us(r.channel.slot_duration_us);
  s.mutable_channel()->set_mtu_bits(r.channel.mtu_bits);
  auto* ch = s.mutable_channel();
  const auto& rc = r.channel;
  ch->set_queue_capacity(rc.queue_capacity);
  ch->set_range_m(rc.range_m);
  ch->set_tx_power_dbm(rc.tx_power_dbm);
  ch->set_reference_loss_db(rc.reference_loss_db);
  ch->set_path_loss_exponent(rc.path_loss_exponent);
  ch->set_shadowing_sigma_db(rc.shadowing_sigma_db);
  ch->set_noise_floor_dbm(rc.noise_floor_dbm);
  ch->set_obstacle_loss_db(rc.obstacle_loss_db);
  ch->mutable_outage()->set_p_good_to_bad(rc.outage.p_good_to_bad);
  ch->mutable_outage()->set_p_bad_to_good(rc.outage.p_bad_to_good);
  ch->mutable_outage()->set_bad_loss(rc.outage.bad_loss);
  s.mutable_nodes()->set_compute_frames_min(r.nodes.compute_frames_min);
  s.mutable_nodes()->set_compute_frames_max(r.nodes.compute_frames_max);
  s.mutable_nodes()->set_refresh_rounds(r.nodes.refresh_rounds);
  s.set_episode_frames(r.episode_frames);
  s.set_seed(r.seed);
  return s;
}

std::string to_json(const idl::Scenario& s) { return to_json_file_text(s); }

}  // namespace tacc::agent
