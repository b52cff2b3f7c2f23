#include "trainer/training/training_log.hpp"

#include <cstdio>

namespace tacc::trainer {

const char* const kTrainingCsvHeader =
    "iteration,episodes,samples,episode_reward,conflict_ratio,bytes_per_frame,convergence_frame,"
    "converged_share,lambda,mean_cost_kb,approx_kl,entropy,transmit_share,wall_s,decisions_per_s,"
    "experience_gaps,experience_missing,experience_invalid\n";

std::string training_csv_preamble(const idl::Provenance& p) {
  std::string out;
  auto line = [&out](const char* name, const std::string& value) {
    if (value.empty()) return;
    std::string v = value;
    for (char& c : v)
      if (c == '\n' || c == '\r') c = ' ';
    out += std::string("# ") + name + ": " + v + "\n";
  };
  line("tool", p.tool());
  line("tool_version", p.tool_version());
  line("command_line", p.command_line());
  for (const auto& l : p.launched_by()) line("launched_by", l);
  line("scenario_file", p.scenario_file());
  line("scenario_digest", p.scenario_digest());
  if (!p.tool().empty()) line("seed", std::to_string(p.seed()));
  return out;
}

std::string training_csv_row(const IterationRecord& r) {
  char row[640];
  std::snprintf(
      row, sizeof row,
      "%d,%lld,%d,%.6f,%.6f,%.2f,%.2f,%.3f,%.6f,%.6f,%.6f,%.6f,%.4f,%.2f,%.0f,%lld,%lld,%lld\n",
      r.iteration, static_cast<long long>(r.episodes), r.samples, r.episode_reward,
      r.conflict_ratio, r.bytes_per_frame, r.convergence_frame, r.converged_share, r.lambda,
      r.mean_cost_kb, r.approx_kl, r.entropy, r.transmit_share, r.wall_s, r.decisions_per_s,
      static_cast<long long>(r.losses.gaps), static_cast<long long>(r.losses.missing),
      static_cast<long long>(r.losses.invalid));
  return row;
}

std::string progress_line(const IterationRecord& r, int last_iteration, double seconds_left,
                          const std::string& note) {
  char line[640];
  std::snprintf(line, sizeof line,
                "iter %d/%d  samples %d  reward %.3f  conflicts %.3f  bytes/frame %.0f  t* %.0f  "
                "lambda %.3f  transmit %.2f  %.0f decisions/s%s  %.0f s left",
                r.iteration, last_iteration, r.samples, r.episode_reward, r.conflict_ratio,
                r.bytes_per_frame, r.convergence_frame, r.lambda, r.transmit_share,
                r.decisions_per_s, note.c_str(), seconds_left);
  return line;
}

}  // namespace tacc::trainer
