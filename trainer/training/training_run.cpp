#include "trainer/training/training_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "agent/common/version.hpp"
#include "agent/scenario/scenario_family.hpp"
#include "trainer/training/cost_limit.hpp"
#include "trainer/training/run_files.hpp"
#include "trainer/training/run_settings.hpp"

namespace tacc::trainer {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

template <typename... Args>
std::string format(const char* fmt, Args... args) {
  char text[1024];
  std::snprintf(text, sizeof text, fmt, args...);
  return text;
}

MocpoOptions learner_options(const TrainingOptions& o) {
  MocpoOptions mo = o.learner;
  mo.algorithm = o.algorithm;
  mo.seed = o.seed;
  mo.constrained = o.constrained;
  mo.cost_scale = 1000.0;  // costs in kB
  return mo;
}

// Whether `rows` are 1..n, every `every`-th iteration up to `n`.
bool every_row(const std::vector<int>& rows, int n, int every) {
  if (static_cast<int>(rows.size()) != n / every) return false;
  for (size_t i = 0; i < rows.size(); ++i)
    if (rows[i] != static_cast<int>(i + 1) * every) return false;
  return true;
}

}  // namespace

TrainingRun::TrainingRun(const TrainingOptions& options, idl::Scenario file, agent::Scenario probe,
                         EpisodeScenarios scenarios, std::string digest, TrainingOutput output,
                         const std::atomic<bool>* stop, const MocpoOptions& learner)
    : o_(options),
      file_(std::move(file)),
      probe_(std::move(probe)),
      scenarios_(std::move(scenarios)),
      digest_(std::move(digest)),
      output_(std::move(output)),
      stop_(stop),
      mocpo_(learner) {}

Result<std::unique_ptr<TrainingRun>> TrainingRun::open(const TrainingOptions& options,
                                                       TrainingOutput output,
                                                       const std::atomic<bool>* stop) {
  TrainingOptions o = options;
  std::optional<Checkpoint> checkpoint;
  if (o.resume) {
    if (o.force)
      return Error::invalid_argument("--force starts a new run: it does not go with --resume");
    auto c = Checkpoint::load(o.out_dir / "checkpoint.pb");
    if (!c) return c.error().with_context("--resume");
    auto resolved = resumed_options(o, *c);
    if (!resolved) return resolved.error().with_context("--resume");
    o = std::move(*resolved);
    checkpoint = std::move(*c);
  }
  Result<idl::Scenario> file = idl::Scenario{};
  std::string digest;
  std::optional<EpisodeScenarios> scenarios;
  if (o.family) {
    auto family = agent::load_family_file(o.scenario_path);
    if (!family) return family.error().with_context("--family");
    digest = agent::fnv1a_hex(family->SerializeAsString());
    file = agent::sample_family(*family, o.seed);
    scenarios = EpisodeScenarios::drawn_from(std::move(*family));
  } else {
    file = agent::load_scenario_file(o.scenario_path);
    if (!file) return file.error();
    digest = agent::fnv1a_hex(file->SerializeAsString());
    scenarios = EpisodeScenarios::fixed(*file);
  }
  if (checkpoint)
    if (auto st = check_resumed_scenario(*checkpoint, o.scenario_path, digest); !st)
      return st.error().with_context("--resume");
  auto probe = agent::resolve_scenario(*file, o.seed);
  if (!probe) return Error{probe.error().code, "invalid scenario:\n" + probe.error().message};
  if (!o.resume)
    if (auto st = claim_run_folder(o.out_dir, o.force); !st) return st.error();
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) return Error::io_error(o.out_dir.string() + ": cannot create: " + ec.message());
  MocpoOptions learner = learner_options(o);
  if (checkpoint && checkpoint->proto().has_run())
    apply_learning_settings(checkpoint->proto().run().learning(), learner);
  std::unique_ptr<TrainingRun> run(new TrainingRun(o, std::move(*file), std::move(*probe),
                                                   std::move(*scenarios), std::move(digest),
                                                   std::move(output), stop, learner));
  if (auto st = run->prepare(checkpoint ? &*checkpoint : nullptr); !st) return st.error();
  return run;
}

Status TrainingRun::prepare(const Checkpoint* checkpoint) {
  provenance_ = tool_provenance("tacc_trainer", o_.command_line);
  std::error_code ec;
  provenance_.set_scenario_file(fs::absolute(o_.scenario_path, ec).string());
  provenance_.set_scenario_digest(digest_);
  provenance_.set_seed(o_.seed);
  double limit_kb = o_.cost_limit_bytes >= 0 ? o_.cost_limit_bytes / 1000.0 : -1.0;
  if (checkpoint) {
    if (auto st = checkpoint->restore(mocpo_); !st) return st.error().with_context("--resume");
    start_ = checkpoint->iteration();
    limit_kb = checkpoint->cost_limit_kb();
    note(format("resumed after iteration %d (lambda %.4f), to iteration %d", start_,
                mocpo_.lambda(), o_.iterations));
    if (!checkpoint->proto().has_learner())
      note(
          "the checkpoint predates the kept optimiser state: the Adam moments and the minibatch "
          "draws restart, so the iterations after it are not the uninterrupted run's");
    if (!checkpoint->proto().has_run())
      note(
          "the checkpoint predates recorded run settings: --episodes-per-iteration, "
          "--unconstrained, the selection and the learner's settings are as given or this "
          "build's; the selection starts afresh");
    else if (!checkpoint->proto().run().has_selection())
      note("the checkpoint predates recorded selection settings and dropped features: the run "
           "goes on with --drop-features " + dropped_features_text(o_) +
           (o_.select_every > 0
                ? ", and its selection rounds choose by " + selection_settings_text(o_)
                : std::string()) +
           " (the flags as given here, or their defaults), which may not be the run's own");
    if (auto st = resume_files(*checkpoint); !st) return st.error().with_context("--resume");
    const auto& average = checkpoint->proto().selection_average();
    if (o_.select_average > 0 && !average.empty())
      average_ = Eigen::Map<const Eigen::VectorXd>(average.data(), average.size());
    else if (o_.select_average > 0 && start_ > 0) {
      note("the checkpoint has no running average of the gate's weights (--select-average): it "
           "starts again from the checkpoint's weights");
      average_ = mocpo_.policy().actor().parameters();
    }
  }
  const CostLimit limit =
      limit_kb < 0
          ? derive_cost_limit(file_, probe_, o_.seed, gate_policy())
          : given_cost_limit(limit_kb, checkpoint ? "from the checkpoint" : "--cost-limit-bytes");
  note(limit.derivation);
  if (o_.cost_before_tstar != 1.0)
    note(format("the bytes an episode sends before its t* count %g x in the cost "
                "(--cost-before-tstar)", o_.cost_before_tstar));
  if (o_.train_news_fits)
    note("the gate has the news-fits rule (--train-with-news-fits): news the last frame had "
         "free slots for is sent without asking the network, and the network learns the other "
         "decisions");
  cost_limit_kb_ = limit.kb_per_decision;
  mocpo_.set_cost_limit(cost_limit_kb_);
  const auto& names = agent::feature_names(mocpo_.policy().feature_set());
  for (const std::string& name : o_.dropped_features) {
    const auto at = std::find(names.begin(), names.end(), name);
    if (at == names.end())
      return Error::invalid_argument("--drop-features: feature set " +
                                     std::to_string(static_cast<int>(mocpo_.policy().feature_set())) +
                                     " has no feature '" + name + "'");
    dropped_.push_back(static_cast<int>(at - names.begin()));
  }
  drop_features();
  // After a restore: the policies this run writes are this run's.
  mocpo_.policy().set_provenance(provenance_);
  mocpo_.policy().set_learning(learning_settings(mocpo_.options()));
  return {};
}

Status TrainingRun::resume_files(const Checkpoint& c) {
  const fs::path csv = o_.out_dir / "training.csv";
  std::error_code ec;
  if (fs::exists(csv, ec)) {
    auto rows = cut_rows_after(csv, start_);
    if (!rows) return rows.error();
    if (!every_row(*rows, start_, 1))
      return Error::corruption(csv.string() + " has " + std::to_string(rows->size()) +
                               " rows up to the checkpoint's iteration " + std::to_string(start_) +
                               ", not iterations 1.." + std::to_string(start_) +
                               ": it is not this run's curve");
    if (o_.iterations > start_)  // a resume with nothing left to do adds nothing
      std::ofstream(csv, std::ios::app)
          << "# resumed after iteration " << start_ << ": " << o_.command_line << "\n";
  } else {
    note(csv.string() + " missing: a new one starts at iteration " + std::to_string(start_ + 1));
  }
  if (o_.select_every <= 0 || !c.proto().has_run()) return {};
  resumed_selection_ = c.proto().selection();
  const fs::path sel = o_.out_dir / "selection.csv";
  if (fs::exists(sel, ec)) {
    auto rows = cut_rows_after(sel, start_);
    if (!rows) return rows.error();
    if (!every_row(*rows, start_, o_.select_every))
      return Error::corruption(sel.string() + " does not list the selection rounds up to the " +
                               "checkpoint's iteration " + std::to_string(start_));
  } else {
    std::ofstream(sel) << kSelectionCsvHeader;
  }
  // The per-threshold rows (several per round) after the checkpoint go too.
  const fs::path per_threshold = o_.out_dir / "selection_thresholds.csv";
  if (fs::exists(per_threshold, ec))
    if (auto rows = cut_rows_after(per_threshold, start_, true); !rows) return rows.error();
  // --select-keep-candidates' files of rounds after the checkpoint (a future the resume drops).
  for (const auto& entry : fs::directory_iterator(o_.out_dir / "candidates", ec))
    if (const auto iteration = candidate_iteration(entry.path().filename().string());
        iteration && *iteration > start_)
      fs::remove(entry.path(), ec);
  return {};
}

SelectionOptions TrainingRun::selection_options() const {
  return SelectionOptions{o_.select_first_seed, o_.select_last_seed, o_.threads,
                          o_.reward,            cost_limit_kb_,     o_.select_rule,
                          o_.select_thresholds, o_.select_tolerance, o_.select_keep_candidates};
}

Status TrainingRun::run(EpisodeSource& source) {
  const fs::path& out = o_.out_dir;
  std::error_code ec;
  const bool fresh = !o_.resume || !fs::exists(out / "training.csv", ec);
  std::ofstream csv(out / "training.csv", fresh ? std::ios::trunc : std::ios::app);
  if (fresh) csv << training_csv_preamble(provenance_) << kTrainingCsvHeader;
  if (o_.select_every > 0) {
    selection_.emplace(out, scenarios_, selection_options(),
                       resumed_selection_ ? &*resumed_selection_ : nullptr);
    if (auto st = selection_->status(); !st) return st;
    if (o_.select_rule == SelectRule::kEventTstar)
      note(format("selection (event-tstar): the event gate's mean t* on the selection seeds is "
                  "%.2f frames (%.1f B per decision; it converges on %d of %zu); the cheapest "
                  "candidate no slower (t* <= %g x the event gate's + %g on every seed, or "
                  "beyond it by %g on average) and converging wherever the event gate does is "
                  "kept",
                  selection_->reference_tstar(), 1000 * selection_->reference().kb_per_decision,
                  static_cast<int>(std::count(selection_->reference().converged.begin(),
                                              selection_->reference().converged.end(), 1)),
                  selection_->reference().converged.size(), o_.select_tolerance.factor,
                  o_.select_tolerance.frames, o_.select_tolerance.mean_excess));
    if (o_.select_average > 0)
      note(format("selection judges the moving average of the gate's weights (--select-average "
                  "%g: a memory of about %.0f iterations), not the iterates",
                  o_.select_average, 1 / (1 - o_.select_average)));
  }
  const auto t0 = Clock::now();
  const int end = o_.iterations;
  int it = start_;
  bool interrupted = false;
  std::optional<IterationRecord> last;
  for (; it < end && !stopped(); ++it) {
    const auto collect_start = Clock::now();
    std::vector<EpisodeOutcome> episodes(o_.episodes_per_iteration);
    if (auto st = source.run_iteration(gate_policy(), it, episodes); !st) {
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
    last = r;
    if (output_.progress) {
      const double per_it = r.wall_s / (it + 1 - start_);
      output_.progress(progress_line(r, end, per_it * (end - it - 1), source.progress_note()));
    }
    if (o_.select_average > 0) average_weights();
    if (selection_ && (it + 1) % o_.select_every == 0)
      if (auto st = selection_->consider(candidate(), it + 1, o_.trained_by); !st) return st;
    if ((it + 1) % o_.checkpoint_every == 0)
      if (auto st = save(it + 1); !st) return st;
  }
  if (auto st = save(it); !st) return st;
  note(format("%d iterations; policy in %s", it, (out / "policy.pb").c_str()));
  // A note per line (several swarms give a line each).
  for (std::string rest = source.closing_note(); !rest.empty();) {
    const size_t newline = rest.find('\n');
    note(rest.substr(0, newline));
    rest = newline == std::string::npos ? "" : rest.substr(newline + 1);
  }
  name_the_policy(last ? &*last : nullptr);
  if (interrupted || stopped())
    return Error::interrupted("interrupted after iteration " + std::to_string(it) +
                              "; checkpoint in " + (out / "checkpoint.pb").string());
  return {};
}

void TrainingRun::name_the_policy(const IterationRecord* last) const {
  const fs::path& out = o_.out_dir;
  if (selection_ && selection_->state().has_best()) {
    const idl::SelectionState& s = selection_->state();
    note(
        format("policy to use: %s (iteration %u, chosen on the selection seeds: reward %.3f, "
               "t* %.1f, %.1f B per decision, %s the cost limit)",
               (out / "best_policy.pb").c_str(), s.best_iteration(), s.best_reward(),
               s.best_convergence_frame(), 1000 * s.best_cost_kb(),
               s.best_feasible() ? "within" : "over"));
    if (selection_->best_threshold() != 0.5)
      note(format("  its greedy threshold: transmit iff P(transmit) > %g (the output bias moved "
                  "by %.4f in best_policy.pb)",
                  selection_->best_threshold(),
                  std::log((1 - selection_->best_threshold()) / selection_->best_threshold())));
    if (o_.select_rule == SelectRule::kEventTstar && !selection_->best_within_reference())
      note("warning: no candidate was within the event gate's t* on the selection seeds "
           "(--select-tolerance); the one least beyond it is kept");
    if (s.best_transmit_share() <= 0)
      note("warning: the selected policy never transmits on the selection seeds");
    return;
  }
  if (selection_)
    note(
        format("no candidate qualified: none of the selection rounds converged on every "
               "selection seed%s (%llu-%llu), so there is no best_policy.pb; %s is the final "
               "iterate, not a selected policy: evaluate it (tacc_eval) before using it",
               o_.select_rule == SelectRule::kEventTstar ? " the event gate converges on" : "",
               static_cast<unsigned long long>(o_.select_first_seed),
               static_cast<unsigned long long>(o_.select_last_seed), (out / "policy.pb").c_str()));
  else
    note(format("policy to use: %s (the final iterate; --select-every chooses among checkpoints)",
                (out / "policy.pb").c_str()));
  if (!last) return;
  if (last->converged_share <= 0)
    note(format("warning: no training episode of iteration %d converged under the final iterate",
                last->iteration));
  if (last->transmit_share <= 0)
    note(format("warning: the final iterate never transmitted in iteration %d", last->iteration));
}

IterationRecord TrainingRun::learn(std::vector<EpisodeOutcome>& episodes, int iteration,
                                   double* decision_count) {
  std::vector<Sample> samples;
  IterationRecord r;
  r.iteration = iteration;
  r.episodes = static_cast<int>(episodes.size());
  double sent = 0, decisions = 0;
  for (auto& ep : episodes) {
    weigh_cost_before_convergence(ep, o_.cost_before_tstar);
    // The gate's every decision counts in the transmit share; the news-fits rule's sends are
    // not the network's actions, so they leave the samples (the network's step before one
    // accrues the reward until its next decision, as under the splice of any decision).
    for (const auto& d : ep.decisions) sent += d.action, ++decisions;
    std::erase_if(ep.decisions, [](const Decision& d) { return d.by_rule; });
    for (auto& d : ep.decisions) {
      d.value = mocpo_.value(d.observation);
      d.cost_value = mocpo_.cost_value(d.observation);
    }
    auto part =
        mocpo_.prepare(aggregate(ep.decisions, ep.reward,
                                 ep.num_agents > 0 ? ep.num_agents : probe_.num_agents(),
                                 o_.aggregation));
    samples.insert(samples.end(), part.begin(), part.end());
    r.episode_reward += ep.mean_reward / episodes.size();
    r.conflict_ratio += ep.conflict_ratio / episodes.size();
    r.bytes_per_frame += ep.bytes_per_frame / episodes.size();
    r.convergence_frame += static_cast<double>(ep.convergence_frame) / episodes.size();
    r.converged_share += ep.converged ? 1.0 / episodes.size() : 0.0;
  }
  const UpdateStats st = mocpo_.update(std::move(samples));
  drop_features();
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
  CheckpointRun run;
  run.seed = o_.seed;
  run.aggregation = o_.aggregation;
  run.cost_limit_kb = cost_limit_kb_;
  run.reward = to_string(o_.reward);
  run.settings = run_settings(o_, provenance_.scenario_file(), provenance_.scenario_digest());
  if (selection_) run.selection = selection_->state();
  run.selection_average.assign(average_.data(), average_.data() + average_.size());
  if (auto st = Checkpoint::of(mocpo_, iteration, run, o_.trained_by).save(o_.out_dir); !st)
    return st;
  return gate_policy().save((o_.out_dir / "policy.pb").string(), iteration, o_.trained_by);
}

void TrainingRun::average_weights() {
  const Eigen::VectorXd& w = mocpo_.policy().actor().parameters();
  if (average_.size() != w.size())
    average_ = w;
  else
    average_ = o_.select_average * average_ + (1 - o_.select_average) * w;
}

agent::GatePolicy TrainingRun::candidate() const {
  agent::GatePolicy p = gate_policy();
  if (o_.select_average > 0) p.mutable_actor().mutable_parameters() = average_;
  return p;
}

agent::GatePolicy TrainingRun::gate_policy() const {
  return o_.train_news_fits ? mocpo_.policy().with_news_fits(true) : mocpo_.policy();
}

void TrainingRun::drop_features() {
  for (int index : dropped_) mocpo_.policy() = mocpo_.policy().without_feature(index);
}

void TrainingRun::note(const std::string& text) const {
  if (output_.note) output_.note(text);
}

}  // namespace tacc::trainer
