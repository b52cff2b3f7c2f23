#include "channel_emulator/record/record_check.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "agent/node/agent_node.hpp"

namespace tacc::channel {

namespace {

std::string at(const std::string& field, int i) { return field + "[" + std::to_string(i) + "]"; }

Error bad(const std::string& field, const std::string& what) {
  return Error::corruption(field + ": " + what);
}

// A node id field: < n.
Status node_id(const std::string& field, uint64_t v, int n) {
  if (v >= static_cast<uint64_t>(n))
    return bad(field, "node " + std::to_string(v) + " out of range, the scenario has " +
                          std::to_string(n) + " agents");
  return {};
}

Status node_list(const std::string& field, const google::protobuf::RepeatedField<uint32_t>& ids,
                 int n) {
  for (int i = 0; i < ids.size(); ++i)
    if (auto st = node_id(at(field, i), ids[i], n); !st) return st;
  return {};
}

Status check_uplink(const std::string& f, const idl::UplinkRecord& u, const agent::Scenario& s) {
  const int m = s.num_tasks();
  if (auto st = node_id(f + ".node", u.node(), s.num_agents()); !st) return st;
  if (u.status() > static_cast<uint32_t>(agent::NodeStatus::kDown))
    return bad(f + ".status", "unknown status " + std::to_string(u.status()));
  const int capacity = s.agents[u.node()].capacity;
  if (u.bundle_size() > capacity)
    return bad(f + ".bundle", std::to_string(u.bundle_size()) + " tasks, agent " +
                                  std::to_string(u.node()) + "'s capacity is " +
                                  std::to_string(capacity));
  for (const char* name : {"bundle", "path"}) {
    const auto& ids = std::string(name) == "bundle" ? u.bundle() : u.path();
    for (int i = 0; i < ids.size(); ++i)
      if (ids[i] >= static_cast<uint32_t>(m))
        return bad(at(f + "." + name, i), "task " + std::to_string(ids[i]) +
                                              " out of range, the scenario has " +
                                              std::to_string(m) + " tasks");
  }
  std::vector<uint32_t> b(u.bundle().begin(), u.bundle().end());
  std::vector<uint32_t> p(u.path().begin(), u.path().end());
  std::sort(b.begin(), b.end());
  std::sort(p.begin(), p.end());
  if (std::adjacent_find(b.begin(), b.end()) != b.end())
    return bad(f + ".bundle", "a task appears twice");
  if (b != p) return bad(f + ".path", "not a permutation of the bundle");
  return {};
}

}  // namespace

Status check_header(const idl::RecordHeader& h, const agent::Scenario& s) {
  const int n = s.num_agents();
  if (h.nodes_size() > n)
    return bad("header.nodes", std::to_string(h.nodes_size()) + " nodes, the scenario has " +
                                   std::to_string(n) + " agents");
  for (int i = 0; i < h.nodes_size(); ++i) {
    const auto& ni = h.nodes(i);
    if (ni.node() != static_cast<uint32_t>(i))
      return bad(at("header.nodes", i) + ".node",
                 "must be " + std::to_string(i) + ", got " + std::to_string(ni.node()));
    const std::string& k = ni.kind();
    if (!k.empty() && k != "virtual" && k != "process" && k != "remote")
      return bad(at("header.nodes", i) + ".kind",
                 "must be virtual, process or remote, got '" + k.substr(0, 64) + "'");
  }
  if (auto st = node_list("header.never_connected", h.never_connected(), n); !st) return st;
  if (h.frames() > kMaxRecordFrames)
    return bad("header.frames", "must be at most " + std::to_string(kMaxRecordFrames) + ", got " +
                                    std::to_string(h.frames()));
  if (!h.clock().empty() && h.clock() != "virtual" && h.clock() != "realtime")
    return bad("header.clock",
               "must be virtual or realtime, got '" + h.clock().substr(0, 64) + "'");
  const auto& vb = h.verdict_bounds();
  if (!std::isfinite(vb.max_lag_s()) || vb.max_lag_s() < 0)
    return bad("header.verdict_bounds.max_lag_s", "must be finite and >= 0");
  if (!(vb.max_missing_share() >= 0 && vb.max_missing_share() <= 1))
    return bad("header.verdict_bounds.max_missing_share", "must be in [0, 1]");
  return {};
}

Status check_frame(const idl::FrameRecord& f, const agent::Scenario& s,
                   const idl::RecordHeader& h) {
  const std::string fr = "frame " + std::to_string(f.frame());
  auto in_frame = [&fr](Status st) -> Status {
    if (st) return st;
    return st.error().with_context(fr);
  };
  if (f.frame() > h.frames())
    return in_frame(bad("frame", "beyond the header's " + std::to_string(h.frames()) + " frames"));
  const int n = s.num_agents();
  std::vector<bool> seen(n, false);
  for (int i = 0; i < f.uplinks_size(); ++i) {
    const std::string field = at("uplinks", i);
    if (auto st = check_uplink(field, f.uplinks(i), s); !st) return in_frame(st);
    if (seen[f.uplinks(i).node()])
      return in_frame(
          bad(field + ".node", "node " + std::to_string(f.uplinks(i).node()) + " answers twice"));
    seen[f.uplinks(i).node()] = true;
  }
  if (auto st = node_list("missing", f.missing(), n); !st) return in_frame(st);
  if (auto st = node_list("went_down", f.went_down(), n); !st) return in_frame(st);
  if (auto st = node_list("late", f.late(), n); !st) return in_frame(st);
  const uint64_t slots = static_cast<uint64_t>(s.channel.slots_per_frame);
  for (int i = 0; i < f.grants_size(); ++i) {
    const auto& g = f.grants(i);
    const std::string field = at("grants", i);
    if (auto st = node_id(field + ".sender", g.sender(), n); !st) return in_frame(st);
    if (g.first_slot() >= slots || static_cast<uint64_t>(g.first_slot()) + g.num_slots() > slots)
      return in_frame(bad(field, "slots " + std::to_string(g.first_slot()) + "+" +
                                     std::to_string(g.num_slots()) + " outside the frame's " +
                                     std::to_string(slots)));
    if (static_cast<uint64_t>(g.bytes()) * 8 >
        static_cast<uint64_t>(g.num_slots()) * static_cast<uint64_t>(s.channel.mtu_bits))
      return in_frame(bad(field + ".bytes", std::to_string(g.bytes()) + " bytes do not fit " +
                                                std::to_string(g.num_slots()) + " slots"));
    if (g.queue_delay_frames() > f.frame())
      return in_frame(bad(field + ".queue_delay_frames",
                          std::to_string(g.queue_delay_frames()) + " frames, longer than the run"));
  }
  for (int i = 0; i < f.deliveries_size(); ++i) {
    const auto& d = f.deliveries(i);
    const std::string field = at("deliveries", i);
    if (auto st = node_id(field + ".source", d.source(), n); !st) return in_frame(st);
    if (auto st = node_id(field + ".receiver", d.receiver(), n); !st) return in_frame(st);
    if (d.slot() >= slots)
      return in_frame(bad(field + ".slot", "slot " + std::to_string(d.slot()) +
                                               " outside the frame's " + std::to_string(slots)));
  }
  for (int i = 0; i < f.rejected_size(); ++i) {
    const std::string field = at("rejected", i);
    if (auto st = node_id(field + ".node", f.rejected(i).node(), n); !st) return in_frame(st);
    if (f.rejected(i).reason().size() > static_cast<size_t>(kMaxRecordReasonBytes))
      return in_frame(bad(field + ".reason",
                          "longer than " + std::to_string(kMaxRecordReasonBytes) + " bytes"));
  }
  if (!std::isfinite(f.lag_s()) || f.lag_s() < 0)
    return in_frame(bad("lag_s", "must be finite and >= 0"));
  return {};
}

}  // namespace tacc::channel
