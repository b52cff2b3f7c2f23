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

namespace {

std::string joined(const std::vector<std::string>& reasons) {
  std::string out;
  for (const auto& r : reasons) out += (out.empty() ? "" : "; ") + r;
  return out;
}

std::string verdict_cell(const SarOutcome& o) {
  if (o.valid) return "yes";
  std::string cell = (o.failed ? "NOT A RESULT: " : "no: ") + joined(o.invalid_reasons);
  for (char& c : cell)
    if (c == '|') c = '/';
  return cell;
}

// A CSV field: quoted, quotes doubled.
std::string csv_text(const std::string& text) {
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

std::string sar_markdown(const agent::Scenario& s, uint64_t seed,
                         const std::vector<SarOutcome>& outcomes, const std::string& made_by) {
  std::ostringstream md;
  md << "# " << s.name << " (seed " << seed << "): " << s.num_agents() << " UAVs, " << s.num_tasks()
     << " survivors, agent processes on the realtime clock\n\n"
     << "| budget | gate | frames | conflict-free | path conflict points | unassigned | served by "
        "deadline | all served by | overhead (B/frame) | valid |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const SarOutcome& o : outcomes) {
    char row[256];
    if (o.failed)
      std::snprintf(row, sizeof row, "| %s s | %s | %d | - | - | - | - | - | - | ",
                    budget_name(o.budget_s).c_str(), o.gate.c_str(), o.frames);
    else
      std::snprintf(row, sizeof row, "| %s s | %s | %d | %s | %d | %d | %d/%d | %.0f s | %.0f | ",
                    budget_name(o.budget_s).c_str(), o.gate.c_str(), o.frames,
                    o.conflict_free ? "yes" : "no", o.conflict_points, o.unassigned,
                    o.served_by_deadline, o.with_deadline, o.makespan_s, o.overhead);
    md << row << verdict_cell(o) << " |\n";
  }
  if (!made_by.empty()) md << "\nMade by " << made_by << ".\n";
  return md.str();
}

std::string write_sar_tables(const std::filesystem::path& dir, const agent::Scenario& s,
                             uint64_t seed, const std::vector<SarOutcome>& outcomes,
                             const std::string& made_by) {
  std::ofstream csv(dir / "sar.csv");
  csv << "budget_s,gate,frames,conflict_free,path_conflict_points,unassigned,served,"
         "with_deadline,served_by_deadline,makespan_s,overhead_bytes_per_frame,lost_nodes,"
         "valid,failed,invalid_reasons\n";
  for (const SarOutcome& o : outcomes)
    csv << o.budget_s << "," << o.gate << "," << o.frames << "," << (o.conflict_free ? 1 : 0) << ","
        << o.conflict_points << "," << o.unassigned << "," << o.served << "," << o.with_deadline
        << "," << o.served_by_deadline << "," << o.makespan_s << "," << o.overhead << ","
        << o.lost_nodes << "," << (o.valid ? 1 : 0) << "," << (o.failed ? 1 : 0) << ","
        << csv_text(joined(o.invalid_reasons)) << "\n";
  const std::string md = sar_markdown(s, seed, outcomes, made_by);
  std::ofstream(dir / "sar.md") << md;
  return md;
}

}  // namespace tacc::launch
