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

// The change vs ACBBA of `e`, NaN where it has none (an ACBBA mean of 0): an empty CSV cell.
double change_of(const idl::Estimate& e) {
  return e.has_change_vs_acbba_pct() ? e.change_vs_acbba_pct() : std::nan("");
}

// The same for the table: "-" where there is none.
std::string change_text(const idl::Estimate& e) {
  return e.has_change_vs_acbba_pct() ? pct(e.change_vs_acbba_pct()) : "-";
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
        << fmt(change_of(e.mean_conflict_ratio()), 2) << ","
        << fmt(e.conflict_ratio().mean(), 6) << "," << fmt(e.overhead_bytes_per_frame().mean(), 2)
        << "," << fmt(e.overhead_bytes_per_frame().ci95(), 2) << ","
        << fmt(change_of(e.overhead_bytes_per_frame()), 2) << ","
        << fmt(e.convergence_frames().mean(), 2) << "," << fmt(e.convergence_frames().ci95(), 2)
        << "," << fmt(e.convergence_ms().mean(), 1) << "," << fmt(e.convergence_ms().ci95(), 1)
        << "," << fmt(change_of(e.convergence_frames()), 2) << ","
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
       << change_text(e.mean_conflict_ratio()) << ") | "
       << fmt(e.overhead_bytes_per_frame().mean(), 0) << " +- "
       << fmt(e.overhead_bytes_per_frame().ci95(), 0) << " ("
       << change_text(e.overhead_bytes_per_frame()) << ") | "
       << fmt(e.convergence_frames().mean(), 1) << " +- " << fmt(e.convergence_frames().ci95(), 1)
       << " (" << change_text(e.convergence_frames()) << ") | "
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

// Training curves, in the manner of Fig. 4: reward, overhead, cost per decision against the
// limit, and convergence per iteration, one colour and dash per method and one legend. Each
// panel's range is the data's, clipped to 3 interquartile ranges beyond the quartiles so that a
// few outlying iterations do not flatten the rest (they run off the panel's edge).
void write_curves_script(const fs::path& out, const ComparisonSetup& setup,
                         const std::vector<Method>& methods) {
  static constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                                             "#17becf", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"};
  constexpr int kNumColours = sizeof(kColours) / sizeof(kColours[0]);
  std::ofstream gp(out / "curves.gp");
  gp << "# gnuplot " << (out / "curves.gp").string() << "\n"
     << "set terminal pngcairo size 1400,900 font 'sans,10' noenhanced\n"
     << "set output '" << (out / "curves.png").string() << "'\n"
     << "set datafile separator ','\n";
  for (size_t i = 0; i < methods.size(); ++i)
    gp << "set linetype " << i + 1 << " lc rgb '" << kColours[i % kNumColours] << "' lw 1.3 dt "
       << 1 + static_cast<int>(i / kNumColours) % 4 << "\n";
  std::string files;
  for (size_t i = 0; i < methods.size(); ++i)
    files += (i ? " " : "") + (out / "train" / methods[i].name / "training.csv").string();
  gp << "files = '" << files << "'\n"
     << "set multiplot layout 2,2 title '" << setup.scenario
     << ": training curves' margins 0.07,0.97,0.14,0.92 spacing 0.08,0.12\n"
     << "set xlabel 'iteration'\nunset key\n";
  // With --reward conflicts the episode reward is minus the conflicts summed over the episode's
  // frames (the end-of-episode ratio is 0 once episodes converge).
  const std::string reward_title = setup.reward == "conflicts"
                                       ? "episode reward = -(conflicts summed over frames)"
                                       : "episode reward (eq. 3)";
  struct Panel {
    std::string column, title, ylabel;
  };
  const Panel panels[] = {
      {"4", reward_title, "reward"},
      {"6", "overhead (eq. 20)", "bytes per frame"},
      {"(1000*$10)", "cost per decision, against the limit c_sup", "bytes per decision"},
      {"7", "convergence time t* (eq. 21)", "frames"}};
  for (size_t k = 0; k < 4; ++k) {
    const Panel& p = panels[k];
    const std::string col = p.column[0] == '(' ? p.column : "$" + p.column;
    gp << "set autoscale y\nlo = 1e300; hi = -1e300\n"
       << "do for [f in files] {\n"
       << "  stats f every ::1 using (" << col << ") nooutput\n"
       << "  iqr = STATS_up_quartile - STATS_lo_quartile\n"
       << "  a = STATS_lo_quartile - 3 * iqr; a = a < STATS_min ? STATS_min : a\n"
       << "  b = STATS_up_quartile + 3 * iqr; b = b > STATS_max ? STATS_max : b\n"
       << "  lo = a < lo ? a : lo; hi = b > hi ? b : hi\n"
       << "}\n";
    if (k == 2 && setup.cost_limit_bytes == setup.cost_limit_bytes) {  // not NaN
      gp << "limit = " << setup.cost_limit_bytes << "\n"
         << "lo = limit < lo ? limit : lo; hi = limit > hi ? limit : hi\n"
         << "set label 1 sprintf('c_sup = %g B', limit) at graph 0.02, first limit offset 0,0.7\n";
    }
    gp << "pad = (hi - lo) * 0.05 + 1e-9\nset yrange [lo - pad : hi + pad]\n"
       << "set title '" << p.title << "'\nset ylabel '" << p.ylabel << "'\n";
    if (k == 3) gp << "set key at screen 0.5, 0.02 center bottom horizontal maxrows 2 width 2\n";
    gp << "plot ";
    for (size_t i = 0; i < methods.size(); ++i)
      gp << (i ? ", " : "") << "'" << (out / "train" / methods[i].name / "training.csv").string()
         << "' every ::1 using 1:(" << col << ") with lines lt " << i + 1 << " title '"
         << methods[i].name << "'";
    if (k == 2 && setup.cost_limit_bytes == setup.cost_limit_bytes)
      gp << ", limit with lines lc rgb 'black' dt 2 lw 1.5 title 'c_sup (cost limit)'";
    gp << "\nunset label 1\n";
  }
  gp << "unset multiplot\n";
}

}  // namespace tacc::launch
