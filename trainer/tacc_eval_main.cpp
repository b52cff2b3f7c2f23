// tacc_eval: evaluates a gate on a range of episode seeds (all nodes virtual) against ACBBA with
// always-transmit on the same seeds, and writes DIR/summary.json with the mean and 95% CI of
// conflict ratio, overhead (bytes per frame), convergence time (frames and ms) and total reward,
// each with its change versus ACBBA in percent.
//   tacc_eval --scenario FILE --gate acbba|always|event|random:P|policy:FILE --seeds A-B --out DIR
// ("acbba" is always-transmit, the gate `full`.) Exit codes: 0 done, 2 bad input, 1 I/O failure.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "agent/common/cli_flags.hpp"
#include "agent/common/json_output.hpp"
#include "channel_emulator/record/run_output.hpp"
#include "idl/eval_summary.pb.h"
#include "trainer/env/inprocess.hpp"

namespace {

using namespace tacc;

int usage_error(const std::string& what) {
  std::cerr << "tacc_eval: " << what
            << "\nusage: tacc_eval --scenario FILE --gate acbba|always|event|random:P|policy:FILE "
               "--seeds A-B --out DIR\n"
               "         [--threads T] [--greedy]\n";
  return 2;
}

// Two-sided 95% Student t quantile for df degrees of freedom.
double t95(int df) {
  static const double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                 2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                 2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                 2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (df < 1) return 0.0;
  return df <= 30 ? table[df - 1] : 1.96 + 2.5 / df;
}

idl::Estimate estimate(const std::vector<double>& x, const std::vector<double>& base) {
  idl::Estimate e;
  const int n = static_cast<int>(x.size());
  double mean = 0, bmean = 0;
  for (double v : x) mean += v / n;
  for (double v : base) bmean += v / n;
  double var = 0;
  for (double v : x) var += (v - mean) * (v - mean);
  var = n > 1 ? var / (n - 1) : 0.0;
  e.set_mean(mean);
  e.set_ci95(n > 1 ? t95(n - 1) * std::sqrt(var / n) : 0.0);
  e.set_acbba_mean(bmean);
  e.set_change_vs_acbba_pct(bmean != 0 ? (mean - bmean) / std::abs(bmean) * 100 : 0.0);
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  auto flags =
      Flags::parse(argc, argv, {"scenario", "gate", "seeds", "out", "threads"}, {"greedy"});
  if (!flags) return usage_error(flags.error().message);
  for (const char* f : {"scenario", "gate", "seeds", "out"})
    if (!flags->has(f)) return usage_error(std::string("--") + f + " is required");
  auto range = flags->get_seed_range("seeds", "");
  if (!range) return usage_error(range.error().message);
  const auto [first, last] = *range;
  std::string spec = *flags->get("gate");
  if (spec == "acbba") spec = "full";
  auto gate = agent::parse_gate(spec);
  if (!gate) return usage_error(gate.error().message);
  gate->greedy = flags->has("greedy");
  auto threads = flags->get_int("threads", 2, 1, 256);
  if (!threads) return usage_error(threads.error().message);
  auto file = agent::load_scenario_file(*flags->get("scenario"));
  if (!file) {
    std::cerr << "tacc_eval: " << file.error().message << "\n";
    return 2;
  }
  auto probe = agent::resolve_scenario(*file, first);
  if (!probe) {
    std::cerr << "tacc_eval: invalid scenario:\n" << probe.error().message << "\n";
    return 2;
  }
  const int n = static_cast<int>(last - first + 1);
  agent::GateOptions acbba;
  acbba.kind = agent::GateKind::kFull;
  std::vector<trainer::EpisodeOutcome> mine(n), base(n);
  std::atomic<int> done{0};
  trainer::parallel_for(n, static_cast<int>(*threads), [&](int i) {
    mine[i] = trainer::run_gated_episode(*file, first + i, *gate);
    base[i] = trainer::run_gated_episode(*file, first + i, acbba);
    const int d = ++done;
    if (d % 5 == 0 || d == n) std::fprintf(stderr, "\rtacc_eval: %d/%d episodes", d, n);
  });
  std::fprintf(stderr, "\n");

  const double frame_ms = 1e3 * probe->channel.frame_duration_s();
  auto column = [&](const std::vector<trainer::EpisodeOutcome>& v, auto get) {
    std::vector<double> out;
    for (const auto& e : v) out.push_back(get(e));
    return out;
  };
  auto ratio = [](const trainer::EpisodeOutcome& e) { return e.conflict_ratio; };
  auto mean_ratio = [](const trainer::EpisodeOutcome& e) { return e.mean_conflict_ratio; };
  auto bytes = [](const trainer::EpisodeOutcome& e) { return e.bytes_per_frame; };
  auto frames = [](const trainer::EpisodeOutcome& e) {
    return static_cast<double>(e.convergence_frame);
  };
  auto ms = [&](const trainer::EpisodeOutcome& e) { return e.convergence_frame * frame_ms; };
  auto reward = [](const trainer::EpisodeOutcome& e) { return e.total_reward; };
  idl::EvalSummary s;
  s.set_scenario(probe->name);
  s.set_gate(*flags->get("gate"));
  s.set_first_seed(first);
  s.set_last_seed(last);
  s.set_episodes(n);
  int converged = 0;
  for (const auto& e : mine) converged += e.converged;
  s.set_converged_episodes(converged);
  *s.mutable_conflict_ratio() = estimate(column(mine, ratio), column(base, ratio));
  *s.mutable_overhead_bytes_per_frame() = estimate(column(mine, bytes), column(base, bytes));
  *s.mutable_convergence_frames() = estimate(column(mine, frames), column(base, frames));
  *s.mutable_convergence_ms() = estimate(column(mine, ms), column(base, ms));
  *s.mutable_total_reward() = estimate(column(mine, reward), column(base, reward));
  *s.mutable_mean_conflict_ratio() = estimate(column(mine, mean_ratio), column(base, mean_ratio));
  const std::filesystem::path out = *flags->get("out");
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (auto st = channel::write_text_file(out / "summary.json", to_json_file_text(s)); !st) {
    std::cerr << "tacc_eval: " << st.message() << "\n";
    return 1;
  }
  auto line = [](const char* name, const idl::Estimate& e) {
    std::printf("%-26s %10.3f +- %-8.3f (ACBBA %10.3f, %+.1f%%)\n", name, e.mean(), e.ci95(),
                e.acbba_mean(), e.change_vs_acbba_pct());
  };
  std::printf("%s, gate %s, seeds %llu-%llu, %d/%d conflict-free\n", s.scenario().c_str(),
              s.gate().c_str(), static_cast<unsigned long long>(first),
              static_cast<unsigned long long>(last), converged, n);
  line("conflict ratio", s.conflict_ratio());
  line("conflict ratio, mean", s.mean_conflict_ratio());
  line("overhead (B/frame)", s.overhead_bytes_per_frame());
  line("convergence (frames)", s.convergence_frames());
  line("convergence (ms)", s.convergence_ms());
  line("total reward", s.total_reward());
  return 0;
}
