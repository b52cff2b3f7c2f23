#include "channel_emulator/live/live_feed.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <charconv>
#include <initializer_list>
#include <string_view>

#include "agent/scenario/scenario.hpp"

namespace tacc::channel {

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// Appends without temporaries: the snapshot is built on the frame loop's thread.
void put(std::string& out, uint64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
template <typename Range>
void put_array(std::string& out, const Range& values) {
  out += '[';
  bool first = true;
  for (const auto v : values) {
    if (!first) out += ',';
    first = false;
    put(out, v);
  }
  out += ']';
}

// The values, comma-separated (no brackets).
void put_array_items(std::string& out, std::initializer_list<uint64_t> values) {
  bool first = true;
  for (const uint64_t v : values) {
    if (!first) out += ',';
    first = false;
    put(out, v);
  }
}

std::string point(const agent::Vec2& p) { return "[" + num(p.x) + "," + num(p.y) + "]"; }

// frames.csv's row as a curve point: [frame, conflicted_tasks, conflict_ratio, bytes,
// deliveries, link_losses] (columns 0, 1, 2, 4, 8 and 9 of RunAccumulator::csv_header()).
std::string curve_point(const std::string& row) {
  std::vector<std::string_view> cells;
  const std::string_view line(row.data(), std::min(row.find('\n'), row.size()));
  for (size_t start = 0; start <= line.size();) {
    const size_t end = std::min(line.find(',', start), line.size());
    cells.push_back(line.substr(start, end - start));
    start = end + 1;
  }
  std::string out = "[";
  for (const size_t c : {0u, 1u, 2u, 4u, 8u, 9u}) {
    if (out.size() > 1) out += ',';
    const std::string_view v = c < cells.size() ? cells[c] : std::string_view();
    const bool numeric = !v.empty() && (std::isdigit(static_cast<unsigned char>(v[0])) ||
                                        (v[0] == '-' && v.size() > 1 && std::isdigit(v[1])));
    out += numeric ? v : "null";
  }
  return out + "]";
}

std::string scene_json(const agent::Scenario& s, const idl::RecordHeader& h, LiveMode mode) {
  std::string out = "{\"name\":" + quoted(s.name) + ",\"mode\":\"" + to_string(mode) +
                    "\",\"seed\":" + std::to_string(h.seed()) + ",\"clock\":" + quoted(h.clock()) +
                    ",\"frames\":" + std::to_string(h.frames()) + ",\"side_m\":" + num(s.side_m) +
                    ",\"slots_per_frame\":" + std::to_string(s.channel.slots_per_frame) +
                    ",\"frame_duration_s\":" + num(s.channel.frame_duration_s()) +
                    ",\"range_m\":" + num(s.channel.range_m) + ",\"obstacles\":[";
  for (size_t i = 0; i < s.obstacles.size(); ++i) {
    out += i ? ",[" : "[";
    for (size_t v = 0; v < s.obstacles[i].size(); ++v)
      out += (v ? "," : "") + point(s.obstacles[i][v]);
    out += "]";
  }
  out += "],\"zones\":[";
  for (size_t i = 0; i < s.interference_zones.size(); ++i) {
    const agent::InterferenceZone& z = s.interference_zones[i];
    out += std::string(i ? "," : "") + "{\"c\":" + point(z.center) + ",\"r\":" + num(z.radius_m) +
           ",\"db\":" + num(z.noise_rise_db) + "}";
  }
  out += "],\"uavs\":[";
  for (int a = 0; a < s.num_agents(); ++a) {
    const auto kind = a < h.nodes_size() ? h.nodes(a).kind() : std::string("virtual");
    out += std::string(a ? "," : "") + "{\"id\":" + std::to_string(a) +
           ",\"start\":" + point(s.agents[a].start) +
           ",\"capacity\":" + std::to_string(s.agents[a].capacity) + ",\"kind\":" + quoted(kind) +
           "}";
  }
  out += "],\"tasks\":[";
  for (int t = 0; t < s.num_tasks(); ++t) {
    const agent::TaskSpec& task = s.tasks[t];
    out += std::string(t ? "," : "") + "{\"id\":" + std::to_string(t) +
           ",\"pos\":" + point(task.position) +
           ",\"deadline_s\":" + (task.deadline_s ? num(*task.deadline_s) : "null") + "}";
  }
  return out + "]}";
}

}  // namespace

const char* to_string(LiveMode m) { return m == LiveMode::kLive ? "live" : "replay"; }

LiveFeed::LiveFeed(LiveMode mode) : mode_(mode) {}

void LiveFeed::on_header(const idl::RecordHeader& header) {
  // The header's scenario is the resolved one (every position fixed), checked by the writer or
  // by the replay before it gets here.
  auto s = agent::resolve_scenario(header.scenario(), header.seed());
  std::string scene = s ? scene_json(*s, header, mode_) : std::string("null");
  agents_ = s ? s->num_agents() : 0;
  path_.assign(agents_, {});
  bundle_.assign(agents_, {});
  down_.assign(agents_, false);
  std::lock_guard<std::mutex> lock(mu_);
  scene_ = std::move(scene);
  planned_frames_ = static_cast<int>(header.frames());
  cv_.notify_all();
}

void LiveFeed::on_frame(const idl::FrameRecord& f, const std::string& csv_row) {
  std::vector<int> status(agents_, -1), transmit(agents_, 0);
  for (const auto& u : f.uplinks()) {
    if (u.node() >= static_cast<uint32_t>(agents_)) continue;
    path_[u.node()].assign(u.path().begin(), u.path().end());
    bundle_[u.node()].assign(u.bundle().begin(), u.bundle().end());
    status[u.node()] = static_cast<int>(u.status());
    transmit[u.node()] = u.transmit() ? 1 : 0;
  }
  for (const uint32_t n : f.went_down())
    if (n < static_cast<uint32_t>(agents_)) down_[n] = true;
  std::string snap;
  snap.reserve(64 + 80 * static_cast<size_t>(agents_) + 16 * f.grants_size() +
               14 * static_cast<size_t>(f.deliveries_size()));
  snap += "{\"frame\":";
  put(snap, f.frame());
  snap += ",\"uavs\":[";
  for (int a = 0; a < agents_; ++a) {
    snap += a ? ",{\"id\":" : "{\"id\":";
    put(snap, static_cast<uint64_t>(a));
    snap += ",\"path\":";
    put_array(snap, path_[a]);
    snap += ",\"bundle\":";
    put_array(snap, bundle_[a]);
    snap += status[a] < 0 ? ",\"status\":-1" : ",\"status\":";
    if (status[a] >= 0) put(snap, static_cast<uint64_t>(status[a]));
    snap += transmit[a] ? ",\"tx\":1" : ",\"tx\":0";
    snap += down_[a] ? ",\"down\":true}" : ",\"down\":false}";
  }
  snap += "],\"grants\":[";
  for (int g = 0; g < f.grants_size(); ++g) {
    const auto& gr = f.grants(g);
    snap += g ? ",[" : "[";
    put_array_items(snap, {gr.sender(), gr.first_slot(), gr.num_slots(), gr.bytes()});
    snap += ']';
  }
  snap += "],\"deliveries\":[";
  for (int d = 0; d < f.deliveries_size(); ++d) {
    const auto& dl = f.deliveries(d);
    snap += d ? ",[" : "[";
    put_array_items(snap, {dl.source(), dl.receiver(), dl.slot()});
    snap += ']';
  }
  snap += "],\"missing\":";
  put_array(snap, f.missing());
  snap += ",\"link_losses\":";
  put(snap, f.link_losses());
  snap += ",\"queue_drops\":";
  put(snap, f.queue_drops());
  snap += '}';
  std::string pt = curve_point(csv_row);
  std::lock_guard<std::mutex> lock(mu_);
  frames_.push_back(std::move(snap));
  points_.push_back(std::move(pt));
  cv_.notify_all();
}

void LiveFeed::on_end() {
  std::lock_guard<std::mutex> lock(mu_);
  done_ = true;
  cv_.notify_all();
}

void LiveFeed::close() {
  std::lock_guard<std::mutex> lock(mu_);
  closed_ = true;
  cv_.notify_all();
}

bool LiveFeed::done() const {
  std::lock_guard<std::mutex> lock(mu_);
  return done_;
}

std::string LiveFeed::state() const {
  std::lock_guard<std::mutex> lock(mu_);
  return std::string("{\"mode\":\"") + to_string(mode_) +
         "\",\"frames\":" + std::to_string(planned_frames_) +
         ",\"recorded\":" + std::to_string(frames_.size()) +
         ",\"done\":" + (done_ ? "true" : "false") + "}";
}

std::optional<std::string> LiveFeed::scene() const {
  std::lock_guard<std::mutex> lock(mu_);
  return scene_;
}

std::optional<std::string> LiveFeed::frame(int n) const {
  std::lock_guard<std::mutex> lock(mu_);
  if (n < 1 || n > static_cast<int>(frames_.size())) return std::nullopt;
  return frames_[n - 1];
}

std::string LiveFeed::points_locked(std::size_t from) const {
  std::string out = "[";
  for (size_t i = from; i < points_.size(); ++i) {
    if (out.size() > 1) out += ',';
    out += points_[i];
  }
  return out + "]";
}

std::string LiveFeed::points(std::size_t from) const {
  std::lock_guard<std::mutex> lock(mu_);
  return points_locked(from);
}

std::optional<LiveFeed::Update> LiveFeed::next_update(int seen,
                                                      std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_for(lock, timeout,
               [&] { return closed_ || static_cast<int>(frames_.size()) > seen || done_; });
  if (closed_ || static_cast<int>(frames_.size()) <= seen) return std::nullopt;
  Update u;
  u.frames = static_cast<int>(frames_.size());
  u.done = done_;
  u.data = "{\"frame\":" + frames_.back() +
           ",\"points\":" + points_locked(static_cast<size_t>(std::max(seen, 0))) + "}";
  return u;
}

}  // namespace tacc::channel
