#include "trainer/training/training_run.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>

#include "agent/common/version.hpp"
#include "trainer/training/checkpoint.hpp"
#include "trainer/training/cost_limit.hpp"
#include "trainer/training/selection.hpp"

namespace tacc::trainer {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

template <typename... Args>
std::string format(const char* fmt, Args... args) {
  char text[512];
  std::snprintf(text, sizeof text, fmt, args...);
  return text;
}

MocpoOptions learner_options(const TrainingOptions& o) {
  MocpoOptions mo;
  mo.algorithm = o.algorithm;
  mo.seed = o.seed;
  mo.constrained = o.constrained;
  mo.cost_scale = 1000.0;  // costs in kB
  return mo;
}

}  // namespace

const char* to_string(RewardKind r) { return r == RewardKind::kEq3 ? "eq3" : "conflicts"; }

Result<RewardKind> parse_reward(const std::string& text) {
  if (text == "eq3") return RewardKind::kEq3;
  if (text == "conflicts") return RewardKind::kConflicts;
  return Error::invalid_argument("must be eq3 or conflicts, got '" + text + "'");
}

TrainingRun::TrainingRun(const TrainingOptions& options, idl::Scenario file, agent::Scenario probe,
                         TrainingOutput output, const std::atomic<bool>* stop)
    : o_(options),
      file_(std::move(file)),
      probe_(std::move(probe)),
      output_(std::move(output)),
      stop_(stop),
      mocpo_(learner_options(options)) {}

Result<std::unique_ptr<TrainingRun>> TrainingRun::open(const TrainingOptions& options,
                                                       TrainingOutput output,
                                                       const std::atomic<bool>* stop) {
  auto file = agent::load_scenario_file(options.scenario_path);
  if (!file) return file.error();
  auto probe = agent::resolve_scenario(*file, options.seed);
  if (!probe) return Error{probe.error().code, "invalid scenario:\n" + probe.error().message};
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) return Error::io_error(options.out_dir.string() + ": cannot create: " + ec.message());
  std::unique_ptr<TrainingRun> run(
      new TrainingRun(options, std::move(*file), std::move(*probe), std::move(output), stop));
  if (auto st = run->prepare(); !st) return st.error();
  return run;
}

Status TrainingRun::prepare() {
  provenance_ = tool_provenance("tacc_trainer", o_.command_line);
  std::error_code ec;
  provenance_.set_scenario_file(fs::absolute(o_.scenario_path, ec).string());
  provenance_.set_scenario_digest(agent::fnv1a_hex(file_.SerializeAsString()));
  provenance_.set_seed(o_.seed);
  double limit_kb = o_.cost_limit_bytes >= 0 ? o_.cost_limit_bytes / 1000.0 : -1.0;
  if (o_.resume) {
    auto checkpoint = Checkpoint::load(o_.out_dir / "checkpoint.pb");
    if (!checkpoint) return checkpoint.error().with_context("--resume");
    if (auto st = checkpoint->restore(mocpo_); !st) return st.error().with_context("--resume");
    start_ = checkpoint->iteration();
    if (limit_kb < 0) limit_kb = checkpoint->cost_limit_kb();
    note(format("resumed after iteration %d (lambda %.4f)", start_, mocpo_.lambda()));
  }
  const CostLimit limit =
      limit_kb < 0 ? derive_cost_limit(file_, probe_, o_.seed, mocpo_.policy())
                   : given_cost_limit(limit_kb, o_.cost_limit_bytes >= 0 ? "--cost-limit-bytes"
                                                                         : "from the checkpoint");
  note(limit.derivation);
  cost_limit_kb_ = limit.kb_per_decision;
  mocpo_.set_cost_limit(cost_limit_kb_);
  // After a restore: the policies this run writes are this run's.
  mocpo_.policy().set_provenance(provenance_);
  return {};
}

Status TrainingRun::run(EpisodeSource& source) {
  const fs::path& out = o_.out_dir;
  std::error_code ec;
  const bool fresh = start_ == 0 || !fs::exists(out / "training.csv", ec);
  std::ofstream csv(out / "training.csv", fresh ? std::ios::trunc : std::ios::app);
  if (fresh) csv << training_csv_preamble(provenance_) << kTrainingCsvHeader;
  std::optional<CheckpointSelection> selection;
  if (o_.select_every > 0)
    selection.emplace(out, file_,
                      SelectionOptions{o_.select_first_seed, o_.select_last_seed, o_.threads,
                                       o_.reward, cost_limit_kb_});
  const auto t0 = Clock::now();
  const int end = start_ + o_.iterations;
  int it = start_;
  bool interrupted = false;
  for (; it < end && !stopped(); ++it) {
    const auto collect_start = Clock::now();
    std::vector<EpisodeOutcome> episodes(o_.episodes_per_iteration);
    if (auto st = source.run_iteration(mocpo_.policy(), it, episodes); !st) {
      if (st.error().code == Code::kInterrupted) {
        interrupted = true;
        break;
      }
      (void)save(it);
      // Whatever the cause, episodes that fail are a failure of the run, not bad input.
      const Error& e = st.error();
      return Error{exit_code(e) == 1 ? e.code : Code::kUnavailable,
                   "iteration " + std::to_string(it + 1) + ": " + e.message};
    }
    const double collect_s = seconds_since(collect_start);
    double decisions = 0;
    IterationRecord r = learn(episodes, it + 1, &decisions);
    r.wall_s = seconds_since(t0);
    r.decisions_per_s = collect_s > 0 ? decisions / collect_s : 0.0;
    r.losses = source.losses();
    csv << training_csv_row(r);
    csv.flush();
    if (output_.progress) {
      const double per_it = r.wall_s / (it + 1 - start_);
      output_.progress(progress_line(r, end, per_it * (end - it - 1), source.progress_note()));
    }
    if (selection && (it + 1) % o_.select_every == 0)
      if (auto st = selection->consider(mocpo_.policy(), it + 1, o_.trained_by); !st) return st;
    if ((it + 1) % o_.checkpoint_every == 0)
      if (auto st = save(it + 1); !st) return st;
  }
  if (auto st = save(it); !st) return st;
  note(format("%d iterations; policy in %s", it, (out / "policy.pb").c_str()));
  if (const std::string closing = source.closing_note(); !closing.empty()) note(closing);
  if (interrupted || stopped())
    return Error::interrupted("interrupted after iteration " + std::to_string(it) +
                              "; checkpoint in " + (out / "checkpoint.pb").string());
  return {};
}

IterationRecord TrainingRun::learn(std::vector<EpisodeOutcome>& episodes, int iteration,
                                   double* decision_count) {
  std::vector<Sample> samples;
  IterationRecord r;
  r.iteration = iteration;
  r.episodes = static_cast<int>(episodes.size());
  double sent = 0, decisions = 0;
  for (auto& ep : episodes) {
    for (auto& d : ep.decisions) {
      d.value = mocpo_.value(d.observation);
      d.cost_value = mocpo_.cost_value(d.observation);
      sent += d.action;
      ++decisions;
    }
    auto part =
        mocpo_.prepare(aggregate(ep.decisions, ep.reward, probe_.num_agents(), o_.aggregation));
    samples.insert(samples.end(), part.begin(), part.end());
    r.episode_reward += ep.mean_reward / episodes.size();
    r.conflict_ratio += ep.conflict_ratio / episodes.size();
    r.bytes_per_frame += ep.bytes_per_frame / episodes.size();
    r.convergence_frame += static_cast<double>(ep.convergence_frame) / episodes.size();
    r.converged_share += ep.converged ? 1.0 / episodes.size() : 0.0;
  }
  const UpdateStats st = mocpo_.update(std::move(samples));
  r.samples = st.samples;
  r.lambda = st.lambda;
  r.mean_cost_kb = st.mean_cost;
  r.approx_kl = st.approx_kl;
  r.entropy = st.entropy;
  r.transmit_share = decisions ? sent / decisions : 0.0;
  *decision_count = decisions;
  return r;
}

Status TrainingRun::save(int iteration) const {
  const CheckpointRun run{o_.seed, o_.aggregation, cost_limit_kb_, to_string(o_.reward)};
  if (auto st = Checkpoint::of(mocpo_, iteration, run, o_.trained_by).save(o_.out_dir); !st)
    return st;
  return mocpo_.policy().save((o_.out_dir / "policy.pb").string(), iteration, o_.trained_by);
}

void TrainingRun::note(const std::string& text) const {
  if (output_.note) output_.note(text);
}

}  // namespace tacc::trainer
