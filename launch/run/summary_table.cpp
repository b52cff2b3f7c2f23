#include "launch/run/summary_table.hpp"

#include <string>

#include "agent/common/json_output.hpp"
#include "idl/run_summary.pb.h"

namespace tacc::launch {

void print_summary_table(const std::filesystem::path& summary_path, std::FILE* out) {
  idl::RunSummary s;
  if (!read_json_file(summary_path.string(), &s)) return;
  std::fprintf(out, "\n%-28s %s\n", "scenario", s.scenario().c_str());
  std::fprintf(out, "%-28s %s\n", "clock", s.clock().c_str());
  std::fprintf(out, "%-28s %s\n", "valid",
               s.valid()    ? "yes"
               : s.failed() ? "NO: the run failed, not a result"
                            : "NO");
  for (const auto& r : s.invalid_reasons()) std::fprintf(out, "%-28s %s\n", "", r.c_str());
  std::fprintf(out, "%-28s %s\n", "algorithm", s.algorithm().c_str());
  if (s.failed()) {
    // Not a result: its figures are the machine's or the failure's, not the scenario's.
    std::fprintf(out, "%-28s %s\n", "results", "not reported (the run failed; see summary.json)");
  } else {
    std::fprintf(out, "%-28s %s (t* = %d of %d frames%s)\n", "conflict-free",
                 s.converged() ? "yes" : "no", s.convergence_step(), s.episode_steps(),
                 s.censored() ? ", censored" : "");
    std::fprintf(out, "%-28s %.4f\n", "conflict ratio (eq. 19)", s.metrics().conflict_ratio());
    std::fprintf(out, "%-28s %.1f B/frame\n", "overhead (eq. 20)",
                 s.metrics().overhead_bytes_per_step());
    std::fprintf(out, "%-28s %.4f\n", "total reward J (eq. 1)", s.metrics().total_reward());
    std::fprintf(out, "%-28s %d\n", "unassigned tasks", s.metrics().unassigned_tasks());
  }
  std::fprintf(out, "%-28s %lld used (%.1f%% occupancy), %lld queue drops\n", "TDMA slots",
               static_cast<long long>(s.channel().slots_used()),
               100 * s.channel().mean_slot_occupancy(),
               static_cast<long long>(s.channel().queue_drops()));
  std::fprintf(out, "%-28s %lld delivered, %lld lost on links\n", "deliveries",
               static_cast<long long>(s.channel().deliveries()),
               static_cast<long long>(s.channel().link_losses()));
  if (s.clock() == "realtime")
    std::fprintf(out, "%-28s max %.2f ms, %lld late uplinks\n", "lag behind wall clock",
                 1e3 * s.realtime().max_lag_s(),
                 static_cast<long long>(s.channel().late_uplinks()));
  std::fprintf(out, "%-6s %-8s %-6s %-7s %-6s %s\n", "node", "kind", "status", "rounds", "sent",
               "path");
  for (int i = 0; i < s.nodes_size(); ++i) {
    const auto& n = s.nodes(i);
    std::string path;
    for (const auto& a : s.assignments())
      if (a.agent() == n.node())
        for (int t : a.path()) path += std::to_string(t) + " ";
    const std::string lost =
        "(lost" + (n.down_reason().empty() ? "" : ": " + n.down_reason()) + ")";
    std::fprintf(out, "%-6d %-8s %-6s %-7d %-6d %s\n", n.node(), n.kind().c_str(),
                 n.status().c_str(), n.rounds(), n.transmissions(),
                 n.status() == "down" ? lost.c_str() : path.c_str());
  }
}

}  // namespace tacc::launch
