#include "channel_emulator/engine/allocation_run.hpp"

#include <chrono>
#include <filesystem>
#include <memory>

#include "agent/allocation/scoring.hpp"
#include "agent/common/version.hpp"
#include "agent/gate/gate_policy.hpp"
#include "channel_emulator/engine/run_scenario.hpp"
#include "channel_emulator/record/allocation_summary.hpp"

namespace tacc::channel {

idl::RunSummary make_allocation_summary(const agent::Scenario& s, const RunOptions& run,
                                        const std::string& medium, uint64_t seed,
                                        const RunResult& r, double wall_time_s) {
  idl::RunSummary summary;
  summary.set_algorithm(to_string(run.algorithm));
  summary.set_medium(run.algorithm == AllocationAlgorithm::kSga ? "none (centralised)" : medium);
  summary.set_scenario(s.name);
  summary.set_seed(seed);
  summary.set_converged(r.converged);
  summary.set_convergence_step(r.convergence_step);
  summary.set_censored(r.censored);
  summary.set_settled_step(r.settled_step);
  summary.set_steps_run(r.steps_run);
  summary.set_episode_steps(r.episode_steps);
  summary.set_wall_time_s(wall_time_s);
  // No channel and no processes: nothing can be lost, late or out of time.
  summary.set_valid(true);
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
  return summary;
}

AllocationRun::AllocationRun(const AllocationRunOptions& options) : options_(options) {}

Result<idl::RunSummary> AllocationRun::run() {
  auto loaded = load_run_scenario(options_.scenario_path, options_.seed);
  if (!loaded) return loaded.error();
  const agent::Scenario& s = loaded->scenario;
  const uint64_t seed = loaded->seed;

  std::unique_ptr<Medium> medium;
  if (options_.medium == MediumKind::kLossy) {
    LossyMediumOptions lo;
    lo.loss_probability = options_.loss;
    lo.max_delay_steps = options_.max_delay_steps;
    lo.seed = options_.medium_seed.value_or(seed);
    medium = std::make_unique<LossyMedium>(s.num_agents(), lo);
  } else {
    medium = std::make_unique<IdealMedium>(s.num_agents());
  }

  const auto t0 = std::chrono::steady_clock::now();
  const RunResult r = run_allocation(s, *medium, options_.run);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  idl::RunSummary summary = make_allocation_summary(s, options_.run, medium->name(), seed, r, wall);
  idl::Provenance& p = *summary.mutable_provenance();
  p = tool_provenance("tacc_allocate", options_.command_line);
  std::error_code ec;
  p.set_scenario_file(std::filesystem::absolute(options_.scenario_path, ec).string());
  p.set_scenario_digest(agent::fnv1a_hex(agent::to_proto(s).SerializeAsString()));
  p.set_seed(seed);
  if (auto st = write_allocation_summary(options_.out, s, summary); !st) return st.error();
  return summary;
}

}  // namespace tacc::channel
