// tacc_allocate: n allocation agents in one process over an ideal or lossy medium, or the
// central SGA reference. Writes DIR/scenario.json (resolved) and DIR/summary.json.
// Exit codes: 0 done, 2 bad flags or scenario, 1 anything else (I/O).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "agent/allocation/scoring.hpp"
#include "agent/common/cli_flags.hpp"
#include "agent/common/json_output.hpp"
#include "agent/scenario/scenario.hpp"
#include "channel_emulator/engine/allocation_runner.hpp"
#include "idl/run_summary.pb.h"

namespace {

constexpr const char* kUsage =
    "usage: tacc_allocate --scenario FILE --out DIR [--algorithm sga|cbba|acbba] [--seed N]\n"
    "         [--medium ideal|lossy] [--loss P] [--max-delay STEPS] [--medium-seed N]\n"
    "         [--acbba-rules total-order|paper] [--refresh STEPS] [--max-steps N] "
    "[--no-early-stop]\n";

int usage_error(const std::string& what) {
  std::cerr << "tacc_allocate: " << what << "\n" << kUsage;
  return 2;
}

bool write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
  return static_cast<bool>(out);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tacc;
  auto flags = Flags::parse(argc, argv,
                            {"scenario", "out", "algorithm", "seed", "medium", "loss", "max-delay",
                             "medium-seed", "acbba-rules", "refresh", "max-steps"},
                            {"no-early-stop", "help"});
  if (!flags) return usage_error(flags.error().message);
  if (flags->has("help")) {
    std::cout << kUsage;
    return 0;
  }
  if (!flags->has("scenario")) return usage_error("--scenario is required");
  if (!flags->has("out")) return usage_error("--out is required");

  channel::RunOptions run;
  if (!channel::parse_algorithm(flags->get_or("algorithm", "acbba"), &run.algorithm))
    return usage_error("--algorithm: must be sga, cbba or acbba, got '" + *flags->get("algorithm") +
                       "'");
  const std::string rules = flags->get_or("acbba-rules", "total-order");
  if (rules == "paper")
    run.acbba_rules = agent::AcbbaRules::kPaper;
  else if (rules != "total-order")
    return usage_error("--acbba-rules: must be total-order or paper, got '" + rules + "'");
  auto refresh = flags->get_int("refresh", 0, 0, 1'000'000);
  auto max_steps = flags->get_int("max-steps", 0, 0, 10'000'000);
  auto loss = flags->get_double("loss", 0.2, 0.0, 1.0);
  auto max_delay = flags->get_int("max-delay", 3, 1, 1000);
  if (auto e = first_error(refresh, max_steps, loss, max_delay)) return usage_error(*e);
  run.acbba_refresh_period_steps = static_cast<int>(*refresh);
  run.max_steps = static_cast<int>(*max_steps);
  run.stop_when_settled = !flags->has("no-early-stop");

  const std::string scenario_path = *flags->get("scenario");
  auto file = agent::load_scenario_file(scenario_path);
  if (!file) {
    std::cerr << "tacc_allocate: " << file.error().message << "\n";
    return 2;
  }
  auto seed = flags->get_uint64("seed", file->seed());
  if (!seed) return usage_error(seed.error().message);
  auto medium_seed = flags->get_uint64("medium-seed", *seed);
  if (!medium_seed) return usage_error(medium_seed.error().message);
  auto resolved = agent::resolve_scenario(*file, *seed);
  if (!resolved) {
    std::cerr << "tacc_allocate: " << scenario_path << ": invalid scenario:\n"
              << resolved.error().message << "\n";
    return 2;
  }
  const agent::Scenario& s = *resolved;

  std::unique_ptr<channel::Medium> medium;
  const std::string medium_name = flags->get_or("medium", "ideal");
  if (medium_name == "ideal") {
    medium = std::make_unique<channel::IdealMedium>(s.num_agents());
  } else if (medium_name == "lossy") {
    channel::LossyMediumOptions lo;
    lo.loss_probability = *loss;
    lo.max_delay_steps = static_cast<int>(*max_delay);
    lo.seed = *medium_seed;
    medium = std::make_unique<channel::LossyMedium>(s.num_agents(), lo);
  } else {
    return usage_error("--medium: must be ideal or lossy, got '" + medium_name + "'");
  }

  const auto t0 = std::chrono::steady_clock::now();
  const channel::RunResult r = channel::run_allocation(s, *medium, run);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  idl::RunSummary summary;
  summary.set_algorithm(channel::to_string(run.algorithm));
  summary.set_medium(run.algorithm == channel::Algorithm::kSga ? "none (centralised)"
                                                               : medium->name());
  summary.set_scenario(s.name);
  summary.set_seed(*seed);
  summary.set_converged(r.converged);
  summary.set_convergence_step(r.convergence_step);
  summary.set_censored(r.censored);
  summary.set_settled_step(r.settled_step);
  summary.set_steps_run(r.steps_run);
  summary.set_episode_steps(r.episode_steps);
  summary.set_wall_time_s(wall);
  auto* m = summary.mutable_metrics();
  m->set_conflict_ratio(r.quality.conflict_ratio);
  m->set_total_reward(r.quality.total_reward);
  m->set_overhead_bytes_per_step(r.overhead_bytes_per_step);
  m->set_unassigned_tasks(r.quality.unassigned_tasks);
  m->set_late_tasks(r.quality.late_tasks);
  m->set_total_bytes(r.total_bytes);
  m->set_messages_sent(r.messages_sent);
  m->set_deliveries(r.deliveries);
  m->set_rejected_messages(r.rejected_messages);
  m->set_max_conflicted_tasks(r.max_conflicted_tasks);
  m->set_peak_slots_per_step(r.peak_slots_per_step);
  m->set_slots_per_frame(s.channel.slots_per_frame);
  for (int a = 0; a < s.num_agents(); ++a) {
    const agent::Scorer scorer(s, a);
    const auto& path = r.bundles[a].path;
    auto* as = summary.add_assignments();
    as->set_agent(a);
    for (size_t i = 0; i < path.size(); ++i) {
      as->add_path(path[i]);
      as->add_arrival_s(scorer.arrival_time_s(path, static_cast<int>(i)));
    }
    as->set_score(scorer.path_score(path));
  }

  const std::filesystem::path out = *flags->get("out");
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::cerr << "tacc_allocate: cannot create " << out << ": " << ec.message() << "\n";
    return 1;
  }
  const std::string json = to_json_file_text(summary);
  if (!write_file(out / "scenario.json", agent::to_json(agent::to_proto(s))) ||
      !write_file(out / "summary.json", json)) {
    std::cerr << "tacc_allocate: cannot write into " << out << "\n";
    return 1;
  }
  std::printf(
      "%-6s %s: converged=%s t*=%d steps=%d conflicts=%.3f reward=%.4f overhead=%.1f B/step "
      "unassigned=%d late=%d -> %s\n",
      summary.algorithm().c_str(), summary.medium().c_str(), r.converged ? "yes" : "no",
      r.convergence_step, r.steps_run, r.quality.conflict_ratio, r.quality.total_reward,
      r.overhead_bytes_per_step, r.quality.unassigned_tasks, r.quality.late_tasks,
      (out / "summary.json").c_str());
  return 0;
}
