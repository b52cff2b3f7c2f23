#include "launch/experiments/comparison_writer.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "agent/common/json_output.hpp"

namespace tacc::launch {

namespace fs = std::filesystem;

std::string format_fixed(double v, int prec) {
  if (std::isnan(v)) return "";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

namespace {

std::string pct(double v) {
  if (std::isnan(v)) return "n/r";
  char b[32];
  std::snprintf(b, sizeof b, "%+.1f%%", v);
  return b;
}

void write_csv(const fs::path& dir, const std::vector<ComparisonRow>& rows) {
  const auto& fmt = format_fixed;
  std::ofstream csv(dir / "comparison.csv");
  csv << "method,conflict_ratio_mean,conflict_ratio_ci95,conflict_ratio_vs_acbba_pct,"
         "conflict_ratio_end,overhead_bytes_per_frame,overhead_ci95,overhead_vs_acbba_pct,"
         "convergence_frames,convergence_frames_ci95,convergence_ms,convergence_ms_ci95,"
         "convergence_vs_acbba_pct,converged_episodes,episodes,train_s,paper_conflicts_pct,"
         "paper_overhead_pct,paper_convergence_pct\n";
  for (const ComparisonRow& r : rows) {
    const auto& e = r.eval;
    csv << r.name << "," << fmt(e.mean_conflict_ratio().mean(), 6) << ","
        << fmt(e.mean_conflict_ratio().ci95(), 6) << ","
        << fmt(e.mean_conflict_ratio().change_vs_acbba_pct(), 2) << ","
        << fmt(e.conflict_ratio().mean(), 6) << "," << fmt(e.overhead_bytes_per_frame().mean(), 2)
        << "," << fmt(e.overhead_bytes_per_frame().ci95(), 2) << ","
        << fmt(e.overhead_bytes_per_frame().change_vs_acbba_pct(), 2) << ","
        << fmt(e.convergence_frames().mean(), 2) << "," << fmt(e.convergence_frames().ci95(), 2)
        << "," << fmt(e.convergence_ms().mean(), 1) << "," << fmt(e.convergence_ms().ci95(), 1)
        << "," << fmt(e.convergence_frames().change_vs_acbba_pct(), 2) << ","
        << e.converged_episodes() << "," << e.episodes() << "," << fmt(r.train_s, 1) << ","
        << (r.method ? fmt(r.method->paper_conflicts, 2) : "") << ","
        << (r.method ? fmt(r.method->paper_overhead, 2) : "") << ","
        << (r.method ? fmt(r.method->paper_convergence, 2) : "") << "\n";
  }
}

void write_json(const fs::path& dir, const ComparisonSetup& setup,
                const std::vector<ComparisonRow>& rows) {
  std::string json =
      "{\n  \"scenario\": \"" + setup.scenario +
      "\",\n  \"iterations\": " + std::to_string(setup.iterations) +
      ",\n  \"episodes_per_iteration\": " + std::to_string(setup.episodes_per_iteration) +
      ",\n  \"seed\": " + std::to_string(setup.seed) + ",\n  \"eval_seeds\": \"" +
      setup.eval_seeds + "\",\n  \"reward\": \"" + setup.reward + "\",\n  \"rows\": [\n";
  for (size_t i = 0; i < rows.size(); ++i) {
    std::string e = to_json_file_text(rows[i].eval);
    while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
    json += "    {\"method\": \"" + rows[i].name + "\", \"train_s\": " +
            (std::isnan(rows[i].train_s) ? std::string("null") : format_fixed(rows[i].train_s, 1)) +
            ", \"eval\": " + e + "}" + (i + 1 < rows.size() ? "," : "") + "\n";
  }
  json += "  ]\n}\n";
  std::ofstream(dir / "comparison.json") << json;
}

void write_markdown(const fs::path& dir, const ComparisonSetup& setup,
                    const std::vector<ComparisonRow>& rows) {
  const auto& fmt = format_fixed;
  std::ofstream md(dir / "comparison.md");
  md << "# " << setup.scenario << ": " << setup.iterations << " iterations x "
     << setup.episodes_per_iteration << " episodes per method (seed " << setup.seed << ", reward "
     << setup.reward << "), evaluated on seeds " << setup.eval_seeds << "\n\n"
     << "Values: mean +- 95% CI over the evaluation seeds; in brackets the change vs ACBBA "
        "(always-transmit); paper: the paper's change vs ACBBA (n/r: not reported). Learned "
        "gates greedy (<method>) and sampled (<method>-sampled).\n\n"
     << "| method | conflict ratio (mean over episode) | overhead (B/frame) | convergence "
        "(frames) | convergence (ms) | conflict-free | paper conflicts / overhead / "
        "convergence |\n|---|---|---|---|---|---|---|\n";
  for (const ComparisonRow& r : rows) {
    const auto& e = r.eval;
    md << "| " << r.name << " | " << fmt(e.mean_conflict_ratio().mean(), 4) << " +- "
       << fmt(e.mean_conflict_ratio().ci95(), 4) << " ("
       << pct(e.mean_conflict_ratio().change_vs_acbba_pct()) << ") | "
       << fmt(e.overhead_bytes_per_frame().mean(), 0) << " +- "
       << fmt(e.overhead_bytes_per_frame().ci95(), 0) << " ("
       << pct(e.overhead_bytes_per_frame().change_vs_acbba_pct()) << ") | "
       << fmt(e.convergence_frames().mean(), 1) << " +- " << fmt(e.convergence_frames().ci95(), 1)
       << " (" << pct(e.convergence_frames().change_vs_acbba_pct()) << ") | "
       << fmt(e.convergence_ms().mean(), 0) << " +- " << fmt(e.convergence_ms().ci95(), 0) << " | "
       << e.converged_episodes() << "/" << e.episodes() << " | "
       << (r.method ? pct(r.method->paper_conflicts) + " / " + pct(r.method->paper_overhead) +
                          " / " + pct(r.method->paper_convergence)
                    : std::string(r.name == "acbba" ? "(reference)" : ""))
       << " |\n";
  }
}

}  // namespace

void write_comparison(const fs::path& dir, const ComparisonSetup& setup,
                      const std::vector<ComparisonRow>& rows) {
  write_csv(dir, rows);
  write_json(dir, setup, rows);
  write_markdown(dir, setup, rows);
}

// Training curves, in the manner of Fig. 4: conflicts, overhead and convergence per iteration.
void write_curves_script(const fs::path& out, const ComparisonSetup& setup,
                         const std::vector<Method>& methods) {
  std::ofstream gp(out / "curves.gp");
  gp << "# gnuplot " << (out / "curves.gp").string() << "\n"
     << "set terminal pngcairo size 1500,450 font 'sans,10' noenhanced\n"
     << "set output '" << (out / "curves.png").string() << "'\n"
     << "set datafile separator ','\nset key outside bottom center horizontal\n"
     << "set multiplot layout 1,3 title '" << setup.scenario << ": training curves'\n"
     << "set xlabel 'iteration'\n";
  // Panel 1: the episode reward; with --reward conflicts it is minus the conflicts summed over
  // the episode's frames (the end-of-episode ratio is 0 once episodes converge).
  const std::string reward_title = setup.reward == "conflicts"
                                       ? "episode reward = -(conflicts summed over frames)"
                                       : "episode reward (eq. 3)";
  const char* panels[][2] = {{"4", reward_title.c_str()},
                             {"6", "overhead (bytes/frame)"},
                             {"7", "convergence time t* (frames)"}};
  for (const auto& p : panels) {
    gp << "set title '" << p[1] << "'\nplot ";
    for (size_t i = 0; i < methods.size(); ++i)
      gp << (i ? ", " : "") << "'" << (out / "train" / methods[i].name / "training.csv").string()
         << "' using 1:" << p[0] << " with lines title '" << methods[i].name << "'";
    gp << "\n";
  }
  gp << "unset multiplot\n";
}

}  // namespace tacc::launch
