#include "agent/scenario/scenario.hpp"

#include <google/protobuf/util/json_util.h>

#include <cmath>
#include <sstream>
#include <tuple>
#include <type_traits>
#include <variant>

#include "agent/common/json_output.hpp"
#include "agent/common/random.hpp"
#include "agent/common/random_streams.hpp"
#include "agent/scenario/bounded_file.hpp"
#include "agent/scenario/json_keys.hpp"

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

const char* to_string(DistanceReading d) {
  switch (d) {
    case DistanceReading::kPath: return "path";
    case DistanceReading::kStart: return "start";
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

// Placement draws have a stream per agent and task: adding a task never moves an agent or
// another task.

idl::Vec2 to_proto(Vec2 v) {
  idl::Vec2 p;
  p.set_x(v.x);
  p.set_y(v.y);
  return p;
}

// The resolved field that parameter `p` fills.
std::variant<int*, double*> field(Scenario& r, Param p) {
  ChannelParams& ch = r.channel;
  switch (p) {
    case Param::kSlotsPerFrame: return &ch.slots_per_frame;
    case Param::kSlotDurationUs: return &ch.slot_duration_us;
    case Param::kMtuBits: return &ch.mtu_bits;
    case Param::kQueueCapacity: return &ch.queue_capacity;
    case Param::kRangeM: return &ch.range_m;
    case Param::kPathLossExponent: return &ch.path_loss_exponent;
    case Param::kShadowingSigmaDb: return &ch.shadowing_sigma_db;
    case Param::kObstacleLossDb: return &ch.obstacle_loss_db;
    case Param::kTxPowerDbm: return &ch.tx_power_dbm;
    case Param::kReferenceLossDb: return &ch.reference_loss_db;
    case Param::kNoiseFloorDbm: return &ch.noise_floor_dbm;
    case Param::kOutagePGoodToBad: return &ch.outage.p_good_to_bad;
    case Param::kOutagePBadToGood: return &ch.outage.p_bad_to_good;
    case Param::kOutageBadLoss: return &ch.outage.bad_loss;
    case Param::kComputeFramesMin: return &r.nodes.compute_frames_min;
    case Param::kComputeFramesMax: return &r.nodes.compute_frames_max;
    case Param::kRefreshRounds: return &r.nodes.refresh_rounds;
    case Param::kFloorRounds: return &r.nodes.floor_rounds;
    case Param::kCount: break;
  }
  return static_cast<int*>(nullptr);
}

void write_field(Scenario& r, Param p, double v) {
  std::visit([v](auto* f) { *f = static_cast<std::remove_pointer_t<decltype(f)>>(v); },
             field(r, p));
}

double read_field(const Scenario& r, Param p) {
  return std::visit([](auto* f) { return static_cast<double>(*f); },
                    field(const_cast<Scenario&>(r), p));
}

// The scenario file's value at `path` ("channel.outage.bad_loss"), if it is set.
std::optional<double> read_parameter(const google::protobuf::Message& root, std::string_view path) {
  const google::protobuf::Message* m = &root;
  while (true) {
    const auto dot = path.find('.');
    const auto* f = m->GetDescriptor()->FindFieldByName(std::string(path.substr(0, dot)));
    const auto* refl = m->GetReflection();
    if (!f || !refl->HasField(*m, f)) return std::nullopt;
    if (dot == std::string_view::npos) {
      if (f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_UINT32)
        return refl->GetUInt32(*m, f);
      return refl->GetDouble(*m, f);
    }
    m = &refl->GetMessage(*m, f);
    path.remove_prefix(dot + 1);
  }
}

void write_parameter(google::protobuf::Message* m, std::string_view path, double v) {
  while (true) {
    const auto dot = path.find('.');
    const auto* f = m->GetDescriptor()->FindFieldByName(std::string(path.substr(0, dot)));
    const auto* refl = m->GetReflection();
    if (dot == std::string_view::npos) {
      if (f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_UINT32)
        refl->SetUInt32(m, f, static_cast<uint32_t>(v));
      else
        refl->SetDouble(m, f, v);
      return;
    }
    m = refl->MutableMessage(m, f);
    path.remove_prefix(dot + 1);
  }
}
}  // namespace

Result<idl::Scenario> parse_scenario_json(const std::string& json) {
  if (json.size() > kMaxScenarioFileBytes)
    return Error::invalid_argument("scenario JSON larger than the limit of " +
                                   std::to_string(kMaxScenarioFileBytes) + " bytes");
  idl::Scenario s;
  if (auto st = parse_json_strictly(json, &s, "scenario"); !st) return st.error();
  return s;
}

Result<idl::Scenario> load_scenario_file(const std::string& path) {
  auto text = read_bounded_file(path, kMaxScenarioFileBytes, "scenario");
  if (!text) return text.error();
  auto parsed = parse_scenario_json(*text);
  if (!parsed) return parsed.error().with_context(path);
  return parsed;
}

Status validate_scenario(const idl::Scenario& s) {
  Checker c;
  const double side = s.map().side_m();
  c.positive("map.side_m", side);
  const bool side_ok = std::isfinite(side) && side > 0;
  if (s.name().size() > kMaxNameBytes)
    c.fail("name", "at most " + std::to_string(kMaxNameBytes) + " bytes, got " +
                       std::to_string(s.name().size()));
  if (s.map().obstacles_size() > kMaxObstacles)
    c.fail("map.obstacles", "at most " + std::to_string(kMaxObstacles) + " obstacles, got " +
                                std::to_string(s.map().obstacles_size()));
  if (s.map().interference_zones_size() > kMaxInterferenceZones)
    c.fail("map.interference_zones", "at most " + std::to_string(kMaxInterferenceZones) +
                                         " zones, got " +
                                         std::to_string(s.map().interference_zones_size()));
  for (int i = 0; i < s.map().obstacles_size(); ++i) {
    const auto& poly = s.map().obstacles(i);
    const std::string f = "map.obstacles[" + std::to_string(i) + "]";
    if (poly.vertices_size() < 3 || poly.vertices_size() > kMaxPolygonVertices)
      c.fail(f + ".vertices", "must have 3 to " + std::to_string(kMaxPolygonVertices) +
                                  " vertices, got " + std::to_string(poly.vertices_size()));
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
    if (a.capacity() < 1 || a.capacity() > static_cast<uint32_t>(kMaxCapacity))
      c.fail(f + ".capacity", "must be in [1, " + std::to_string(kMaxCapacity) + "], got " +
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
    if (t.reward().has_base_reward()) {
      const double r = t.reward().base_reward();
      c.positive(f + ".reward.base_reward", r);
      if (std::isfinite(r) && r > kMaxBaseReward)
        c.fail(f + ".reward.base_reward", "must be at most " + num(kMaxBaseReward) +
                                              " (bids travel as 32-bit floats), got " + num(r));
    }
    if (t.reward().has_distance_scale_m())
      c.positive(f + ".reward.distance_scale_m", t.reward().distance_scale_m());
    c.non_negative(f + ".service_time_s", t.service_time_s());
    if (t.has_deadline_s()) c.positive(f + ".deadline_s", t.deadline_s());
  }

  if (!std::isfinite(s.discount()) || s.discount() <= 0 || s.discount() > 1)
    c.fail("discount", "must be in (0, 1], got " + num(s.discount()));
  if (const std::string& d = s.reward().distance(); !d.empty() && d != "path" && d != "start")
    c.fail("reward.distance", "must be path or start, got '" + d + "'");
  const auto& np = s.nodes();
  for (const ParameterSpec& p : kParameters) {
    if (p.id == Param::kComputeFramesMax) {  // the one rule that reads another field
      const uint32_t cmin = np.has_compute_frames_min() ? np.compute_frames_min()
                                                        : default_int(Param::kComputeFramesMin);
      const uint32_t cmax = np.has_compute_frames_max() ? np.compute_frames_max()
                                                        : default_int(Param::kComputeFramesMax);
      if (cmax < cmin || cmax > p.max)
        c.fail(std::string(p.path),
               "must be in [compute_frames_min, 10000], got " + std::to_string(cmax));
      continue;
    }
    if (auto v = read_parameter(s, p.path))
      if (auto why = check_parameter(p, *v); !why.empty()) c.fail(std::string(p.path), why);
  }
  if (s.episode_frames() < 1 || s.episode_frames() > static_cast<uint32_t>(kMaxEpisodeFrames))
    c.fail("episode_frames", "must be in [1, " + std::to_string(kMaxEpisodeFrames) + "], got " +
                                 std::to_string(s.episode_frames()));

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
    spec.start =
        draw(a.start(), Rng::stream(seed, {streams::kAgentStart, static_cast<uint64_t>(i)}));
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
        draw(t.position(), Rng::stream(seed, {streams::kTaskPosition, static_cast<uint64_t>(i)}));
    if (t.reward().has_base_reward()) spec.base_reward = t.reward().base_reward();
    if (t.reward().has_distance_scale_m()) spec.distance_scale_m = t.reward().distance_scale_m();
    spec.service_time_s = t.service_time_s();
    if (t.has_deadline_s()) spec.deadline_s = t.deadline_s();
    r.tasks.push_back(spec);
  }
  r.discount = s.discount();
  r.distance_reading =
      s.reward().distance() == "start" ? DistanceReading::kStart : DistanceReading::kPath;
  for (const ParameterSpec& p : kParameters)
    if (auto v = read_parameter(s, p.path)) write_field(r, p.id, *v);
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
  s.mutable_reward()->set_distance(to_string(r.distance_reading));
  for (const ParameterSpec& p : kParameters) write_parameter(&s, p.path, read_field(r, p.id));
  s.set_episode_frames(r.episode_frames);
  s.set_seed(r.seed);
  return s;
}

std::string to_json(const idl::Scenario& s) { return to_json_file_text(s); }

}  // namespace tacc::agent
