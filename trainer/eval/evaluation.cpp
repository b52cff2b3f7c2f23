#include "trainer/eval/evaluation.hpp"

#include <atomic>
#include <cstdio>
#include <vector>

#include "agent/common/json_output.hpp"
#include "agent/scenario/scenario.hpp"
#include "channel_emulator/record/run_output.hpp"
#include "trainer/env/inprocess.hpp"
#include "trainer/eval/statistics.hpp"

namespace tacc::trainer {
namespace {

using Metric = std::function<double(const EpisodeOutcome&)>;

std::vector<double> column(const std::vector<EpisodeOutcome>& episodes, const Metric& metric) {
  std::vector<double> out;
  for (const auto& e : episodes) out.push_back(metric(e));
  return out;
}

idl::Estimate estimate_of(const std::vector<EpisodeOutcome>& mine,
                          const std::vector<EpisodeOutcome>& base, const Metric& metric) {
  const Estimate e = estimate(column(mine, metric), column(base, metric));
  idl::Estimate out;
  out.set_mean(e.mean);
  out.set_ci95(e.ci95);
  out.set_acbba_mean(e.baseline_mean);
  if (const auto c = defined_change_pct(e.mean, e.baseline_mean)) out.set_change_vs_acbba_pct(*c);
  return out;
}

void append_line(std::string& out, const char* name, const idl::Estimate& e) {
  const std::string change = change_text(e.has_change_vs_acbba_pct(), e.change_vs_acbba_pct());
  char line[160];
  std::snprintf(line, sizeof line, "%-26s %10.3f +- %-8.3f (ACBBA %10.3f, %s)\n", name, e.mean(),
                e.ci95(), e.acbba_mean(), change.c_str());
  out += line;
}

}  // namespace

Result<idl::EvalSummary> evaluate(const EvaluationOptions& o, const EvaluationProgress& progress) {
  auto file = agent::load_scenario_file(o.scenario_path);
  if (!file) return file.error();
  auto probe = agent::resolve_scenario(*file, o.first_seed);
  if (!probe) return Error{probe.error().code, "invalid scenario:\n" + probe.error().message};
  const int n = static_cast<int>(o.last_seed - o.first_seed + 1);
  agent::GateOptions acbba;
  acbba.kind = agent::GateKind::kFull;
  std::vector<EpisodeOutcome> mine(n), base(n);
  std::atomic<int> done{0};
  parallel_for(n, o.threads, [&](int i) {
    mine[i] = run_gated_episode(*file, o.first_seed + i, o.gate);
    base[i] = run_gated_episode(*file, o.first_seed + i, acbba);
    const int d = ++done;
    if (progress) progress(d, n);
  });

  const double frame_ms = 1e3 * probe->channel.frame_duration_s();
  idl::EvalSummary s;
  s.set_scenario(probe->name);
  s.set_gate(o.gate_name);
  s.set_first_seed(o.first_seed);
  s.set_last_seed(o.last_seed);
  s.set_episodes(n);
  int converged = 0;
  for (const auto& e : mine) converged += e.converged;
  s.set_converged_episodes(converged);
  *s.mutable_conflict_ratio() =
      estimate_of(mine, base, [](const EpisodeOutcome& e) { return e.conflict_ratio; });
  *s.mutable_overhead_bytes_per_frame() =
      estimate_of(mine, base, [](const EpisodeOutcome& e) { return e.bytes_per_frame; });
  *s.mutable_convergence_frames() = estimate_of(
      mine, base, [](const EpisodeOutcome& e) { return static_cast<double>(e.convergence_frame); });
  *s.mutable_convergence_ms() = estimate_of(
      mine, base, [&](const EpisodeOutcome& e) { return e.convergence_frame * frame_ms; });
  *s.mutable_total_reward() =
      estimate_of(mine, base, [](const EpisodeOutcome& e) { return e.total_reward; });
  *s.mutable_mean_conflict_ratio() =
      estimate_of(mine, base, [](const EpisodeOutcome& e) { return e.mean_conflict_ratio; });
  return s;
}

Status write_summary(const std::filesystem::path& dir, const idl::EvalSummary& summary) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  return channel::write_text_file(dir / "summary.json", to_json_file_text(summary));
}

std::string summary_table(const idl::EvalSummary& s) {
  std::string out = s.scenario() + ", gate " + s.gate() + ", seeds " +
                    std::to_string(s.first_seed()) + "-" + std::to_string(s.last_seed()) + ", " +
                    std::to_string(s.converged_episodes()) + "/" + std::to_string(s.episodes()) +
                    " conflict-free\n";
  append_line(out, "conflict ratio", s.conflict_ratio());
  append_line(out, "conflict ratio, mean", s.mean_conflict_ratio());
  append_line(out, "overhead (B/frame)", s.overhead_bytes_per_frame());
  append_line(out, "convergence (frames)", s.convergence_frames());
  append_line(out, "convergence (ms)", s.convergence_ms());
  append_line(out, "total reward", s.total_reward());
  return out;
}

}  // namespace tacc::trainer
