#include "channel_emulator/metrics/run_verdict.hpp"

#include <algorithm>
#include <cstdio>
#include <set>

namespace tacc::channel {

idl::VerdictBounds default_verdict_bounds(double frame_duration_s, bool realtime,
                                          double realtime_scale) {
  idl::VerdictBounds b;
  if (realtime && realtime_scale > 0)
    b.set_max_lag_s(kMaxLagFrames * frame_duration_s / realtime_scale);
  b.set_max_missing_share(kMaxMissingShare);
  return b;
}

bool is_non_finite_bid(const std::string& reason) {
  // agent/allocation/bid_message.cpp's decode() refuses a NaN or infinite bid with "non-finite
  // bid".
  return reason.find("non-finite") != std::string::npos;
}

std::string node_list(std::vector<int> nodes) {
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  std::string out;
  for (size_t i = 0; i < nodes.size();) {
    size_t j = i;
    while (j + 1 < nodes.size() && nodes[j + 1] == nodes[j] + 1) ++j;
    out += (out.empty() ? "" : ", ") + std::to_string(nodes[i]);
    if (j > i) out += (j == i + 1 ? ", " : "-") + std::to_string(nodes[j]);
    i = j + 1;
  }
  return out;
}

namespace {

std::string format(const char* fmt, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

std::string nodes_phrase(const std::vector<int>& nodes) {
  return (nodes.size() == 1 ? "node " : "nodes ") + node_list(nodes);
}

}  // namespace

void judge_run(const RunFacts& facts, idl::RunSummary* s) {
  std::vector<std::string> failures, reasons;
  const int n = s->nodes_size();
  const std::set<int> never(s->never_connected().begin(), s->never_connected().end());
  std::vector<int> never_connected(never.begin(), never.end());
  std::vector<int> lost;  // during the run
  std::string lost_detail;
  int down = 0;
  for (const auto& node : s->nodes()) {
    if (node.status() != "down") continue;
    ++down;
    if (never.count(node.node())) continue;
    lost.push_back(node.node());
    if (lost.size() <= 10)
      lost_detail += (lost_detail.empty() ? "" : ", ") + std::to_string(node.node()) +
                     " at frame " + std::to_string(node.down_at_frame()) +
                     (node.down_reason().empty() ? "" : " (" + node.down_reason() + ")");
  }
  // The lag first: on a machine too loaded to keep up, lost nodes and missed uplinks follow from
  // it, so it is the reason to read first.
  const auto& rt = s->realtime();
  const auto& bounds = s->verdict_bounds();
  if (s->clock() == "realtime" && bounds.max_lag_s() > 0 && rt.max_lag_s() > bounds.max_lag_s())
    failures.push_back(
        format("the realtime clock fell %.3f s behind the wall clock (bound %.3f s): "
               "the run's timing is the machine's load; not a result",
               rt.max_lag_s(), bounds.max_lag_s()));

  if (n > 0 && static_cast<int>(never_connected.size()) == n) {
    failures.push_back("no node ever connected (" + std::to_string(n) + " of " + std::to_string(n) +
                       "): nothing ran");
  } else if (n > 0 && down == n) {
    failures.push_back("every node was lost (" + std::to_string(n) + " of " + std::to_string(n) +
                       "): no allocation is left");
  }
  if (!never_connected.empty() && static_cast<int>(never_connected.size()) < n)
    reasons.push_back(nodes_phrase(never_connected) + " never connected (" +
                      std::to_string(never_connected.size()) + " of " + std::to_string(n) + ")");
  if (!lost.empty())
    reasons.push_back(std::to_string(lost.size()) + " of " + std::to_string(n) + " " +
                      (lost.size() == 1 ? "node" : "nodes") +
                      " lost during the run: " + lost_detail + (lost.size() > 10 ? ", ..." : ""));
  if (!facts.non_finite_bids.empty())
    reasons.push_back(nodes_phrase(facts.non_finite_bids) +
                      " sent non-finite bids; their uplinks were refused (check the scenario's "
                      "rewards)");
  const auto& ch = s->channel();
  // Never-connected nodes owe frame 1 only; they have a reason of their own.
  const int64_t owed = ch.expected_uplinks() - static_cast<int64_t>(never_connected.size());
  const int64_t missed = ch.missing_uplinks() - static_cast<int64_t>(never_connected.size());
  if (bounds.max_missing_share() > 0 && owed > 0 && missed > bounds.max_missing_share() * owed)
    reasons.push_back(std::to_string(missed) + " of " + std::to_string(owed) +
                      format(" uplinks (%.1f%%) missed their frame", 100.0 * missed / owed) +
                      (ch.late_uplinks() > 0
                           ? " (" + std::to_string(ch.late_uplinks()) + " arrived late)"
                           : std::string()) +
                      format("; bound %.0f%%", 100.0 * bounds.max_missing_share()));
  if (s->interrupted())
    reasons.push_back("interrupted after " + std::to_string(s->steps_run()) + " of " +
                      std::to_string(s->episode_steps()) + " frames");

  s->clear_invalid_reasons();
  for (const auto& r : failures) s->add_invalid_reasons(r);
  for (const auto& r : reasons) s->add_invalid_reasons(r);
  s->set_failed(!failures.empty());
  s->set_valid(failures.empty() && reasons.empty());
}

std::string verdict_lines(const idl::RunSummary& s, const std::string& prefix) {
  if (s.valid()) return "";
  std::string out = prefix + (s.failed() ? "run FAILED (not a result):\n" : "run INVALID:\n");
  for (const auto& r : s.invalid_reasons()) out += prefix + "  " + r + "\n";
  return out;
}

}  // namespace tacc::channel
