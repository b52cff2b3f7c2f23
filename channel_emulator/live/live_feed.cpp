#include "channel_emulator/live/live_feed.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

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

template <typename Range>
std::string int_array(const Range& values) {
  std::string out = "[";
  for (const auto v : values) {
    if (out.size() > 1) out += ',';
    out += std::to_string(v);
  }
  return out + "]";
}

std::string point(const agent::Vec2& p) { return "[" + num(p.x) + "," + num(p.y) + "]"; }

// frames.csv's row as a curve point: [frame, conflicted_tasks, conflict_ratio, bytes,
// deliveries, link_losses] (columns 0, 1, 2, 4, 8 and 9 of RunAccumulator::csv_header()).
std::string curve_point(const std::string& row) {
  std::vector<std::string> cells;
  std::stringstream in(row.substr(0, row.find('\n')));
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  std::string out = "[";
  for (const size_t c : {0u, 1u, 2u, 4u, 8u, 9u}) {
    if (out.size() > 1) out += ',';
    const std::string v = c < cells.size() ? cells[c] : "";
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
  std::string snap = "{\"frame\":" + std::to_string(f.frame()) + ",\"uavs\":[";
  for (int a = 0; a < agents_; ++a)
    snap += std::string(a ? "," : "") + "{\"id\":" + std::to_string(a) +
            ",\"path\":" + int_array(path_[a]) + ",\"bundle\":" + int_array(bundle_[a]) +
            ",\"status\":" + std::to_string(status[a]) + ",\"tx\":" + std::to_string(transmit[a]) +
            ",\"down\":" + (down_[a] ? "true" : "false") + "}";
  snap += "],\"grants\":[";
  for (int g = 0; g < f.grants_size(); ++g) {
    const auto& gr = f.grants(g);
    snap += std::string(g ? "," : "") + "[" + std::to_string(gr.sender()) + "," +
            std::to_string(gr.first_slot()) + "," + std::to_string(gr.num_slots()) + "," +
            std::to_string(gr.bytes()) + "]";
  }
  snap += "],\"deliveries\":[";
  for (int d = 0; d < f.deliveries_size(); ++d) {
    const auto& dl = f.deliveries(d);
    snap += std::string(d ? "," : "") + "[" + std::to_string(dl.source()) + "," +
            std::to_string(dl.receiver()) + "," + std::to_string(dl.slot()) + "]";
  }
  snap += "],\"missing\":" + int_array(f.missing()) +
          ",\"link_losses\":" + std::to_string(f.link_losses()) +
          ",\"queue_drops\":" + std::to_string(f.queue_drops()) + "}";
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
