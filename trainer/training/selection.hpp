// Checkpoint selection (tacc_trainer --select-every K): every K iterations the policy is run
// greedily on the selection seeds (neither training nor evaluation seeds) and DIR/best_policy.pb
// keeps the best so far among the candidates that qualify; DIR/selection.csv lists every
// candidate. The final iterate is not always the best. The selection's best so far is kept in
// the checkpoint, so that a resumed run goes on choosing among the same candidates.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "agent/common/status.hpp"
#include "agent/gate/gate_policy.hpp"
#include "idl/policy.pb.h"
#include "trainer/env/episode_scenarios.hpp"
#include "trainer/env/inprocess.hpp"

namespace tacc::trainer {

// A candidate's score on the selection seeds (means over the episodes).
struct SelectionScore {
  double episode_reward = 0.0;     // mean episode reward (EpisodeOutcome::mean_reward)
  double convergence_frame = 0.0;  // mean t*
  double kb_per_decision = 0.0;    // bytes per gate decision / 1000, over all the episodes
  double converged_share = 0.0;  // share of the episodes that converged (conflict-free at the end)
  double transmit_share = 0.0;   // share of the gate decisions that transmitted
  std::vector<double> convergence_frames;  // t* of each episode, in order
  std::vector<char> converged;             // whether each episode converged, in order
};

SelectionScore score_episodes(const std::vector<EpisodeOutcome>& episodes);

// Whether a candidate may be kept at all: it converges on every selection seed. A policy that
// never transmits where messages are needed leaves conflicts, so it does not qualify either.
bool qualifies(const SelectionScore& score);

// How the best candidate is chosen among those that qualify (tacc_trainer --select-rule).
//   reward: one within the cost limit (feasible) beats one over it; among the feasible the
//     highest episode reward wins, among the infeasible the cheapest.
//   event-tstar: one no slower than the event gate on any selection seed (the reference: t* at
//     most F x the event gate's + N frames on every seed, or beyond that by at most E on average:
//     SelectTolerance, by default 1 x + 1 frame and E = 0) beats one
//     slower; among those the cheapest (bytes per decision) wins, among the slower the one with
//     the least excess (the sum over the seeds of the t* beyond that bound, each over the event
//     gate's t*). Seed by seed, not the mean: a family's large swarms, where the event gate is
//     slow, would hide a gate that is slower on every small one. What a gate is judged by: no
//     slower than the hand-made rule, and as few bytes as possible. The cost limit is only
//     reported. Without per-seed figures (a restored best) the means are compared.
// Ties keep the earlier one.
enum class SelectRule { kReward, kEventTstar };

// event-tstar's bound on a candidate's t* on one selection seed: factor x the event gate's t* +
// frames; and how much of it may be exceeded: the excess (the sum over the seeds of the t*
// beyond the bound, each over the event gate's t*) may be up to mean_excess x the number of
// seeds, a mean relative slowdown (tacc_trainer --select-tolerance F,N[,E]). With many draws
// some single episode is always a few frames slower by chance; E = 0 asks for none.
struct SelectTolerance {
  double factor = 1.0;
  double frames = 1.0;
  double mean_excess = 0.0;
  double bound(double event_tstar) const { return factor * event_tstar + frames; }
  // factor in [1, 10], frames in [0, 1000], mean_excess in [0, 1] (false for NaN): the flag's
  // bounds and a checkpoint's.
  bool in_bounds() const {
    return factor >= 1 && factor <= 10 && frames >= 0 && frames <= 1000 && mean_excess >= 0 &&
           mean_excess <= 1;
  }
};

// The most greedy thresholds one selection tries (--select-thresholds; a checkpoint with more is
// corrupt).
inline constexpr size_t kMaxSelectThresholds = 1000;

// The largest decay of --select-average's moving average (0.999: a memory of about 1000
// iterations); a checkpoint beyond it is corrupt.
inline constexpr double kMaxSelectAverage = 0.999;

// "F,N" or "F,N,E" with F in [1, 10], N in [0, 1000] and E in [0, 1] (the --select-tolerance
// text); the error names the given text.
Result<SelectTolerance> parse_select_tolerance(const std::string& text);

// "reward" | "event-tstar" (the --select-rule names); the error names the given text.
const char* to_string(SelectRule r);
Result<SelectRule> parse_select_rule(const std::string& text);

class BestCandidate {
 public:
  explicit BestCandidate(double cost_limit_kb, SelectRule rule = SelectRule::kReward,
                         double reference_tstar = 0.0)
      : cost_limit_kb_(cost_limit_kb), rule_(rule) {
    reference_.convergence_frame = reference_tstar;
  }
  BestCandidate(double cost_limit_kb, SelectRule rule, SelectionScore reference,
                SelectTolerance tolerance = {})
      : cost_limit_kb_(cost_limit_kb),
        rule_(rule),
        reference_(std::move(reference)),
        tolerance_(tolerance) {}
  // Whether `score` is within the cost limit.
  bool feasible(const SelectionScore& score) const;
  // Whether `score` may be kept at all: under event-tstar with the event gate's per-seed
  // figures, it converges on every seed the event gate converges on (a draw where the hand-made
  // rule leaves a conflict standing too says nothing against a candidate); else qualifies().
  bool candidate_qualifies(const SelectionScore& score) const;
  // Whether `score` qualifies and beats the best so far (the first qualifying candidate always
  // does); if so it becomes the best.
  bool offer(const SelectionScore& score);
  // How far `score`'s t* is beyond the reference's (event-tstar, the rule above; 0 under
  // reward), and whether it is not at all.
  double excess(const SelectionScore& score) const;
  bool within_reference(const SelectionScore& score) const;
  // Puts back a best kept in a checkpoint (feasible as recorded; its t* is the score's).
  void restore(const SelectionScore& best, bool feasible);
  bool has_best() const { return have_best_; }
  // Whether the best so far is within the reference (within_reference when it was offered or
  // restored).
  bool best_within() const { return best_within_; }
  bool best_feasible() const { return best_feasible_; }

 private:
  double cost_limit_kb_;
  SelectRule rule_;
  SelectionScore reference_;
  SelectTolerance tolerance_;
  bool have_best_ = false, best_feasible_ = false;
  double best_reward_ = 0.0, best_cost_kb_ = 0.0, best_tstar_ = 0.0, best_excess_ = 0.0;
  bool best_within_ = false;
};

struct SelectionOptions {
  uint64_t first_seed = 900001;  // the selection seeds, both included
  uint64_t last_seed = 900010;
  int threads = 2;
  RewardKind reward = RewardKind::kConflicts;
  double cost_limit_kb = 0.0;  // c_sup
  SelectRule rule = SelectRule::kReward;
  // The greedy thresholds tried on every candidate (tacc_trainer --select-thresholds): the
  // greedy gate transmits iff P(transmit) > t; a trained policy whose probabilities are calibrated
  // for sampling may hold back greedily at t = 0.5 where it would transmit at a lower t. Each t is
  // a candidate of its own, saved with its output bias moved by log((1 - t) / t) (so that the
  // deployed greedy rule, logit > 0, is the threshold). Empty: {0.5}.
  std::vector<double> thresholds;
  SelectTolerance tolerance;  // event-tstar's bound
  // Every candidate (each round, each threshold) saved as
  // DIR/candidates/iteration_K_threshold_T.pb, with its threshold folded in as in best_policy.pb
  // (tacc_trainer --select-keep-candidates): with selection_thresholds.csv's per-seed t*, another
  // rule can be judged after the run without training again.
  bool keep_candidates = false;
};

// The event gate on the selection seeds (their scenarios as the candidates see them), and a
// policy greedily on them: the scores a selection round compares (deterministic: the same
// episodes every time). On o.threads threads.
SelectionScore event_score(const EpisodeScenarios& scenarios, const SelectionOptions& o);
SelectionScore greedy_score(const EpisodeScenarios& scenarios, const agent::GatePolicy& policy,
                            const SelectionOptions& o);

// --select-keep-candidates' file of a candidate, in DIR/candidates/, and the iteration of such a
// file name (nullopt for another name).
std::string candidate_file_name(int iteration, double threshold);
std::optional<int> candidate_iteration(const std::string& file_name);

// The selection rounds of one run, writing into `dir`. Not thread-safe.
class CheckpointSelection {
 public:
  // A fresh selection starts DIR/selection.csv afresh (header line). A resumed one (`resumed`:
  // the checkpoint's state) appends to it (the run has cut it back to the checkpoint) and puts
  // the checkpoint's best back into best_policy.pb (or removes a best_policy.pb from after the
  // checkpoint, when none qualified by then). Errors are reported by status(). With a family
  // (`scenarios`), selection seed s runs the family's draw for s: held-out scenarios, since the
  // selection seeds are never training seeds.
  CheckpointSelection(const std::filesystem::path& dir, const idl::Scenario& scenario,
                      const SelectionOptions& options,
                      const idl::SelectionState* resumed = nullptr);
  CheckpointSelection(const std::filesystem::path& dir, EpisodeScenarios scenarios,
                      const SelectionOptions& options,
                      const idl::SelectionState* resumed = nullptr);
  Status status() const { return status_; }

  // Scores `policy` (greedy, on the selection seeds, in this process), appends its row to
  // selection.csv and, if it qualifies and is the best so far, saves it as best_policy.pb with
  // `iteration` as its version. Errors: I/O (best_policy.pb).
  // With several thresholds every one is a candidate; selection.csv gets the round's best by
  // the rule (best = 1 if any of them became the best so far), and
  // DIR/selection_thresholds.csv one row per threshold.
  Status consider(const agent::GatePolicy& policy, int iteration, const std::string& trained_by);
  // The threshold of the best kept in this process (0.5 until one is; a resumed run's best keeps
  // its moved bias but reads 0.5 here).
  double best_threshold() const { return best_threshold_; }
  // Whether the best kept in this process is within the reference (event-tstar).
  bool best_within_reference() const { return best_.best_within(); }

  // The best so far, with its policy, for the checkpoint.
  const idl::SelectionState& state() const { return state_; }
  // event-tstar: the event gate's mean t* on the selection seeds (run once, at construction; a
  // resumed run computes the same again); 0 under reward.
  double reference_tstar() const { return reference_.convergence_frame; }
  // event-tstar: the event gate's whole score on the selection seeds (its bytes per decision,
  // for comparison); zeros under reward.
  const SelectionScore& reference() const { return reference_; }

 private:
  // The greedy episodes of `candidate` on the selection seeds, scored.
  SelectionScore score_of(const agent::GatePolicy& candidate) const;
  std::filesystem::path dir_;
  EpisodeScenarios scenarios_;
  SelectionOptions o_;
  SelectionScore reference_;
  BestCandidate best_;
  idl::SelectionState state_;
  std::ofstream csv_;
  std::ofstream thresholds_csv_;
  double best_threshold_ = 0.5;
  Status status_;
};

// The header of selection.csv (with its newline).
extern const char* const kSelectionCsvHeader;

}  // namespace tacc::trainer
