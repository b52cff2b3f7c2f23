#include "launch/experiments/sar_report.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

namespace tacc::launch {

std::string budget_name(double b) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", b);
  return buf;
}

std::string sar_markdown(const agent::Scenario& s, uint64_t seed,
                         const std::vector<SarOutcome>& outcomes) {
  std::ostringstream md;
  md << "# " << s.name << " (seed " << seed << "): " << s.num_agents() << " UAVs, " << s.num_tasks()
     << " survivors, agent processes on the realtime clock\n\n"
     << "| budget | gate | frames | conflict-free | path conflict points | unassigned | served by "
        "deadline | all served by | overhead (B/frame) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const SarOutcome& o : outcomes) {
    char row[256];
    std::snprintf(row, sizeof row, "| %s s | %s | %d | %s | %d | %d | %d/%d | %.0f s | %.0f |\n",
                  budget_name(o.budget_s).c_str(), o.gate.c_str(), o.frames,
                  o.conflict_free ? "yes" : "no", o.conflict_points, o.unassigned,
                  o.served_by_deadline, o.with_deadline, o.makespan_s, o.overhead);
    md << row;
  }
  return md.str();
}

std::string write_sar_tables(const std::filesystem::path& dir, const agent::Scenario& s,
                             uint64_t seed, const std::vector<SarOutcome>& outcomes) {
  std::ofstream csv(dir / "sar.csv");
  csv << "budget_s,gate,frames,conflict_free,path_conflict_points,unassigned,served,"
         "with_deadline,served_by_deadline,makespan_s,overhead_bytes_per_frame,lost_nodes\n";
  for (const SarOutcome& o : outcomes)
    csv << o.budget_s << "," << o.gate << "," << o.frames << "," << (o.conflict_free ? 1 : 0) << ","
        << o.conflict_points << "," << o.unassigned << "," << o.served << "," << o.with_deadline
        << "," << o.served_by_deadline << "," << o.makespan_s << "," << o.overhead << ","
        << o.lost_nodes << "\n";
  const std::string md = sar_markdown(s, seed, outcomes);
  std::ofstream(dir / "sar.md") << md;
  return md;
}

}  // namespace tacc::launch
