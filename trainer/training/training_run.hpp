// A training run of tacc_trainer: MOCPO (or a baseline) on spliced asynchronous experience, from
// a fresh start or resumed from DIR/checkpoint.pb, iterations of episodes from an EpisodeSource,
// writing into DIR: training.csv (one row per iteration), policy.pb and checkpoint.pb (every K
// iterations, at the end, on a stop request and when the episodes fail), and with checkpoint
// selection best_policy.pb and selection.csv (trainer/training/selection.hpp). Every policy it
// writes carries its provenance (tool, version, command line, scenario file and digest, seed),
// and a fresh training.csv starts with the same as "# " lines (training_csv_preamble).
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "agent/common/status.hpp"
#include "agent/scenario/scenario.hpp"
#include "trainer/env/inprocess.hpp"
#include "trainer/rl/baselines.hpp"
#include "trainer/rl/experience.hpp"
#include "trainer/rl/mocpo.hpp"
#include "trainer/training/checkpoint.hpp"
#include "trainer/training/episode_source.hpp"
#include "trainer/training/selection.hpp"
#include "trainer/training/training_log.hpp"

namespace tacc::trainer {

struct TrainingOptions {
  std::string scenario_path;       // a scenario file, or with `family` a family file
  bool family = false;             // --family: each episode draws its scenario from the family
  std::filesystem::path out_dir;
  int iterations = 100;            // the run's total, also when resuming (not this many more)
  uint64_t seed = 1;               // the networks' initialisation and the episodes' seeds
  int episodes_per_iteration = 4;  // 1..64
  int threads = 2;                 // in-process episodes at once (training and selection)
  int checkpoint_every = 10;       // iterations
  double cost_limit_bytes = -1.0;  // c_sup in bytes per decision; < 0: the checkpoint's when
                                   // resuming, else eq. 5-6 (trainer/training/cost_limit.hpp)
  bool constrained = true;         // false: lambda stays 0
  // The weight in the cost of the bytes of decisions taken before their episode's t* (every
  // decision of a censored episode), in [0, 1]: 1 charges every byte alike (eq. 5-6); 0 only the
  // bytes sent once the allocation has settled (its refreshes), so that the constraint pulls on
  // what is redundant after convergence and not on the messages that make it (--cost-before-tstar).
  double cost_before_tstar = 1.0;
  bool resume = false;             // continue from out_dir/checkpoint.pb
  bool force = false;              // a fresh run replaces the run out_dir holds (run_files.hpp)
  Aggregation aggregation = Aggregation::kSplice;
  RewardKind reward = RewardKind::kConflicts;  // eq3 telescopes (README): not the default
  Algorithm algorithm = Algorithm::kMocpo;
  int select_every = 0;                 // checkpoint selection every K iterations; 0: none
  uint64_t select_first_seed = 900001;  // the selection seeds, both included
  uint64_t select_last_seed = 900010;
  // How selection chooses (selection.hpp). Recorded in the checkpoint (run settings'
  // selection): a resumed run keeps them; one from an older checkpoint uses the flags', by
  // default event-tstar for a family.
  SelectRule select_rule = SelectRule::kReward;
  std::vector<double> select_thresholds;  // --select-thresholds (selection.hpp); empty: 0.5
  SelectTolerance select_tolerance;       // --select-tolerance (selection.hpp)
  bool select_keep_candidates = false;    // --select-keep-candidates (selection.hpp)
  // --select-average D: the selection's candidates are the exponential moving average of the
  // gate's weights over the iterations (after the first update the weights themselves, then
  // average <- D average + (1 - D) weights after every update) instead of the iterates; 0: the
  // iterates. Recorded with the selection settings, and the average itself in the checkpoint.
  double select_average = 0.0;
  // --drop-features: names of the policy's feature set whose first-layer weights are kept at zero
  // from the start and after every update, so the trained gate never reads them (the policy file
  // keeps its set; the command line in its provenance names them). In the checkpoint's run
  // settings: a resumed run keeps them (one from an older checkpoint takes the flag as given).
  std::vector<std::string> dropped_features;
  // What a run of restarts delivers as DIR/best_policy.pb (restarts.hpp): --combine ensemble,
  // the ensemble of every restart's selected policy instead of the best of them; --news-fits,
  // the delivered file with the news-fits rule (agent/gate/gate.hpp). Both only with --restarts;
  // neither changes the training or the selection. In the checkpoint's run settings.
  bool ensemble = false;
  bool news_fits = false;
  // --train-with-news-fits: the gate has the news-fits rule in the training and selection
  // episodes, and every policy the run writes has it (policy.pb, best_policy.pb, candidates; a
  // run of restarts delivers it too). The network learns only the decisions the rule leaves
  // it: the rule's sends are no samples of the update (TrainingRun::learn). In the checkpoint's
  // run settings.
  bool train_news_fits = false;
  std::string trained_by;  // the command line, recorded in the policies written
  // The command line quoted for a shell (agent/common/version.hpp's command_line): the
  // provenance of the policies written and of training.csv.
  std::string command_line;
  // The flags given on the command line, without dashes ("seed", "reward", "unconstrained", ...).
  // On resume every setting that shapes the run and is not given comes from the checkpoint; one
  // given must agree with it (trainer/training/run_settings.hpp).
  std::set<std::string> given_flags;
  // The learner's hyperparameters as the learning flags set them (network sizes, learning rates,
  // clip, entropy, GAE lambda, epochs, ...: training_flags.hpp's kLearningFlags). Its algorithm,
  // seed, constrained, cost_scale and cost_limit are not read: they come from the fields above.
  MocpoOptions learner;
};

// Where the run's user-facing lines go (without a newline); the program decides how they look.
struct TrainingOutput {
  std::function<void(const std::string&)> note;      // "resumed after iteration 3 (lambda ...)"
  std::function<void(const std::string&)> progress;  // one line per iteration; empty: quiet
};

class TrainingRun {
 public:
  // Loads and checks the scenario, builds the learner and settles c_sup (a warm-up episode when it
  // is derived). Fresh: refuses an out_dir that holds a run unless `force`, which removes its run
  // files (trainer/training/run_files.hpp), and creates out_dir. Resuming: restores every setting
  // that shapes the run from the checkpoint and refuses a given flag that contradicts it
  // (run_settings.hpp), restores the learner and the selection's best, and cuts training.csv
  // and selection.csv back to the checkpoint's iteration. Errors: bad input (the scenario; the
  // folder; the checkpoint or a contradiction, "--resume: ..."), I/O (out_dir). `stop`, if given,
  // is polled by run() and must outlive the run.
  static Result<std::unique_ptr<TrainingRun>> open(const TrainingOptions& options,
                                                   TrainingOutput output,
                                                   const std::atomic<bool>* stop = nullptr);

  // The iterations up to options().iterations in all, with episodes from `source`. A stop request
  // ends the run after checkpointing (Error interrupted, whether the iteration under way is
  // finished is the source's affair); failed episodes checkpoint the iterations done and end it
  // as a failure ("iteration N: ...", exit code 1 whatever the cause). Its last notes name the
  // policy to use and warn when it never converged or never transmitted. Errors: I/O
  // (checkpoint, policy), unavailable, interrupted.
  Status run(EpisodeSource& source);

  // The options the run goes by: as given, or, resuming, with the checkpoint's settings.
  const TrainingOptions& options() const { return o_; }
  // The scenario file (with a family: its draw for the run's seed, which c_sup is derived on).
  const idl::Scenario& scenario() const { return file_; }
  // Where the episodes' scenarios come from (the file, or the family).
  const EpisodeScenarios& episode_scenarios() const { return scenarios_; }
  const agent::Scenario& resolved_scenario() const { return probe_; }
  int start_iteration() const { return start_; }  // iterations done before this run
  double cost_limit_kb() const { return cost_limit_kb_; }
  // What the run's selection rounds go by (the seeds, threads, rule, bound and thresholds).
  SelectionOptions selection_options() const;
  const Mocpo& learner() const { return mocpo_; }
  // What made this run's outputs (the scenario digest is of the file's message).
  const idl::Provenance& provenance() const { return provenance_; }

 private:
  TrainingRun(const TrainingOptions& options, idl::Scenario file, agent::Scenario probe,
              EpisodeScenarios scenarios, std::string digest, TrainingOutput output,
              const std::atomic<bool>* stop, const MocpoOptions& learner_options);
  Status prepare(const Checkpoint* checkpoint);
  Status resume_files(const Checkpoint& checkpoint);
  // Values and GAE of the episodes, one update: the record without its clock and loss fields,
  // and the number of decisions in `decision_count`.
  IterationRecord learn(std::vector<EpisodeOutcome>& episodes, int iteration,
                        double* decision_count);
  Status save(int iteration) const;
  // The closing notes: the policy to use, and what is wrong with it.
  void name_the_policy(const IterationRecord* last) const;
  void note(const std::string& text) const;
  // Zeroes the first-layer weights of the dropped features (--drop-features).
  void drop_features();
  // --select-average: folds the gate's weights after an update into average_.
  void average_weights();
  // What a selection round judges: the gate, with --select-average its averaged weights.
  agent::GatePolicy candidate() const;
  // The gate the episodes run and the files hold: the network, with the news-fits rule under
  // --train-with-news-fits.
  agent::GatePolicy gate_policy() const;
  bool stopped() const { return stop_ && stop_->load(); }

  TrainingOptions o_;
  idl::Scenario file_;
  agent::Scenario probe_;
  EpisodeScenarios scenarios_;
  std::string digest_;  // of the scenario or family message
  TrainingOutput output_;
  const std::atomic<bool>* stop_;
  Mocpo mocpo_;
  int start_ = 0;
  double cost_limit_kb_ = 0.0;
  idl::Provenance provenance_;
  std::optional<idl::SelectionState> resumed_selection_;  // the checkpoint's, when resuming
  std::optional<CheckpointSelection> selection_;          // with --select-every, during run()
  std::vector<int> dropped_;                              // --drop-features, as input indices
  Eigen::VectorXd average_;  // --select-average's running average of the actor's weights
};

}  // namespace tacc::trainer
