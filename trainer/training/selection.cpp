#include "trainer/training/selection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>

#include "agent/common/cli_flags.hpp"

namespace tacc::trainer {

const char* const kSelectionCsvHeader =
    "iteration,episode_reward,convergence_frame,bytes_per_decision,within_limit,best,"
    "converged_share,transmit_share,qualifies\n";

SelectionScore score_episodes(const std::vector<EpisodeOutcome>& episodes) {
  const int n = static_cast<int>(episodes.size());
  SelectionScore s;
  double cost = 0, decided = 0, sent = 0;
  for (const auto& e : episodes) {
    s.episode_reward += e.mean_reward / n;
    s.convergence_frame += static_cast<double>(e.convergence_frame) / n;
    s.converged_share += e.converged ? 1.0 / n : 0.0;
    s.convergence_frames.push_back(e.convergence_frame);
    s.converged.push_back(e.converged ? 1 : 0);
    for (const auto& d : e.decisions) cost += d.cost, sent += d.action, ++decided;
  }
  s.kb_per_decision = decided ? cost / decided / 1000.0 : 0.0;
  s.transmit_share = decided ? sent / decided : 0.0;
  return s;
}

const char* to_string(SelectRule r) {
  return r == SelectRule::kEventTstar ? "event-tstar" : "reward";
}

Result<SelectRule> parse_select_rule(const std::string& text) {
  if (text == "reward") return SelectRule::kReward;
  if (text == "event-tstar") return SelectRule::kEventTstar;
  return Error::invalid_argument("must be reward or event-tstar, got '" + text + "'");
}

Result<SelectTolerance> parse_select_tolerance(const std::string& text) {
  const auto bad = [&] {
    return Error::invalid_argument(
        "must be F,N or F,N,E (t* at most F x the event gate's + N frames, beyond it a mean "
        "relative excess of E; F in [1, 10], N in [0, 1000], E in [0, 1]), got '" + text + "'");
  };
  const std::vector<std::string> parts = split_list(text);
  if (parts.size() < 2 || parts.size() > 3) return bad();
  double v[3] = {0, 0, 0};
  for (size_t i = 0; i < parts.size(); ++i) {
    char* end = nullptr;
    v[i] = std::strtod(parts[i].c_str(), &end);
    if (parts[i].empty() || *end != '\0') return bad();
  }
  const SelectTolerance t{v[0], v[1], v[2]};
  if (!t.in_bounds()) return bad();
  return t;
}

// Every episode converged (a share summed from n terms of 1/n may fall a rounding short of 1).
bool qualifies(const SelectionScore& s) { return s.converged_share > 1.0 - 1e-9; }

bool BestCandidate::candidate_qualifies(const SelectionScore& s) const {
  const std::vector<char>& ref = reference_.converged;
  if (rule_ != SelectRule::kEventTstar || ref.empty() || ref.size() != s.converged.size())
    return qualifies(s);
  for (size_t d = 0; d < ref.size(); ++d)
    if (ref[d] && !s.converged[d]) return false;
  return true;
}

bool BestCandidate::feasible(const SelectionScore& s) const {
  return s.kb_per_decision <= cost_limit_kb_;
}

double BestCandidate::excess(const SelectionScore& s) const {
  if (rule_ != SelectRule::kEventTstar) return 0.0;
  const std::vector<double>& ref = reference_.convergence_frames;
  if (ref.empty() || ref.size() != s.convergence_frames.size())
    return std::max(0.0, s.convergence_frame - reference_.convergence_frame);
  double sum = 0.0;
  for (size_t d = 0; d < ref.size(); ++d)
    sum += std::max(0.0, s.convergence_frames[d] - tolerance_.bound(ref[d])) /
           std::max(1.0, ref[d]);
  return sum;
}

bool BestCandidate::within_reference(const SelectionScore& s) const {
  const size_t seeds = reference_.convergence_frames.size() == s.convergence_frames.size()
                           ? reference_.convergence_frames.size()
                           : 0;
  return excess(s) <= tolerance_.mean_excess * static_cast<double>(seeds) + 1e-12;
}

bool BestCandidate::offer(const SelectionScore& s) {
  if (!candidate_qualifies(s)) return false;
  if (rule_ == SelectRule::kEventTstar) {
    const double ex = excess(s);
    const bool in = within_reference(s), best_in = have_best_ && best_within_;
    const bool better =
        !have_best_ || (in && !best_in) ||
        (in == best_in && (in ? s.kb_per_decision < best_cost_kb_
                              : ex < best_excess_ ||
                                    (ex == best_excess_ && s.convergence_frame < best_tstar_)));
    if (better) restore(s, feasible(s));
    return better;
  }
  const bool ok = feasible(s);
  const bool better = !have_best_ || (ok && !best_feasible_) ||
                      (ok == best_feasible_ &&
                       (ok ? s.episode_reward > best_reward_ : s.kb_per_decision < best_cost_kb_));
  if (better) restore(s, ok);
  return better;
}

void BestCandidate::restore(const SelectionScore& s, bool feasible) {
  have_best_ = true;
  best_feasible_ = feasible;
  best_reward_ = s.episode_reward;
  best_cost_kb_ = s.kb_per_decision;
  best_tstar_ = s.convergence_frame;
  best_excess_ = excess(s);
  best_within_ = within_reference(s);
}

SelectionScore event_score(const EpisodeScenarios& scenarios, const SelectionOptions& o) {
  const int n = static_cast<int>(o.last_seed - o.first_seed + 1);
  std::vector<EpisodeOutcome> episodes(n);
  agent::GateOptions gate;
  gate.kind = agent::GateKind::kEvent;
  gate.record = true;  // for its bytes per decision
  parallel_for(n, o.threads, [&](int e) {
    const uint64_t seed = o.first_seed + e;
    episodes[e] = run_gated_episode(scenarios.at(seed), seed, gate, e, o.reward);
    for (auto& d : episodes[e].decisions) d.action = d.cost > 0;
  });
  return score_episodes(episodes);
}

SelectionScore greedy_score(const EpisodeScenarios& scenarios, const agent::GatePolicy& policy,
                            const SelectionOptions& o) {
  const int n = static_cast<int>(o.last_seed - o.first_seed + 1);
  std::vector<EpisodeOutcome> episodes(n);
  parallel_for(n, o.threads, [&](int e) {
    const uint64_t seed = o.first_seed + e;
    episodes[e] = run_episode(scenarios.at(seed), seed, policy, true, e, o.reward);
  });
  return score_episodes(episodes);
}

CheckpointSelection::CheckpointSelection(const std::filesystem::path& dir,
                                         const idl::Scenario& scenario,
                                         const SelectionOptions& options,
                                         const idl::SelectionState* resumed)
    : CheckpointSelection(dir, EpisodeScenarios::fixed(scenario), options, resumed) {}

CheckpointSelection::CheckpointSelection(const std::filesystem::path& dir,
                                         EpisodeScenarios scenarios,
                                         const SelectionOptions& options,
                                         const idl::SelectionState* resumed)
    : dir_(dir),
      scenarios_(std::move(scenarios)),
      o_(options),
      reference_(options.rule == SelectRule::kEventTstar ? event_score(scenarios_, options)
                                                         : SelectionScore{}),
      best_(options.cost_limit_kb, options.rule, reference_, options.tolerance),
      csv_(dir / "selection.csv", resumed ? std::ios::app : std::ios::trunc) {
  if (!resumed) {
    csv_ << kSelectionCsvHeader;
  } else {
    state_ = *resumed;
    const auto best = dir_ / "best_policy.pb";
    if (state_.has_best()) {
      SelectionScore s;
      s.episode_reward = state_.best_reward();
      s.kb_per_decision = state_.best_cost_kb();
      s.convergence_frame = state_.best_convergence_frame();
      auto policy = agent::GatePolicy::from_proto(state_.best_policy());
      // Under event-tstar the kept best is judged per seed like every new candidate: its
      // per-seed t* are not in the checkpoint, so it runs once more on the selection seeds
      // (deterministic: the same episodes as when it was chosen).
      if (policy && o_.rule == SelectRule::kEventTstar) s = score_of(*policy);
      best_.restore(s, state_.best_feasible());
      if (!policy)
        status_ = policy.error();
      else
        status_ = policy->save(best.string(), state_.best_policy().version(),
                               state_.best_policy().trained_by());
    } else {
      std::error_code ec;
      std::filesystem::remove(best, ec);
    }
  }
  if (status_ && !csv_)
    status_ = Error::io_error((dir / "selection.csv").string() + ": cannot write");
  if (std::error_code ec; status_ && o_.keep_candidates &&
                          !std::filesystem::create_directories(dir / "candidates", ec) && ec)
    status_ = Error::io_error((dir / "candidates").string() + ": cannot create: " + ec.message());
  // The event gate's t* per selection seed, the reference of every candidate's
  // convergence_frames in selection_thresholds.csv (the same on every resume).
  if (status_ && o_.rule == SelectRule::kEventTstar) {
    std::ofstream ref(dir / "selection_reference.csv", std::ios::trunc);
    ref << "seed,convergence_frame,converged\n";
    for (size_t d = 0; d < reference_.convergence_frames.size(); ++d)
      ref << o_.first_seed + d << "," << reference_.convergence_frames[d] << ","
          << (reference_.converged[d] ? 1 : 0) << "\n";
    if (!ref) status_ = Error::io_error((dir / "selection_reference.csv").string() + ": cannot write");
  }
}

std::string candidate_file_name(int iteration, double threshold) {
  char name[64];
  std::snprintf(name, sizeof name, "iteration_%d_threshold_%.10g.pb", iteration, threshold);
  return name;
}

std::optional<int> candidate_iteration(const std::string& file_name) {
  int iteration = 0;
  if (std::sscanf(file_name.c_str(), "iteration_%d_threshold_", &iteration) != 1) return {};
  return iteration;
}

namespace {

// Per-seed values for one CSV field: "v1;v2;...".
std::string joined(const std::vector<double>& values) {
  std::ostringstream out;
  for (size_t i = 0; i < values.size(); ++i) out << (i ? ";" : "") << values[i];
  return out.str();
}

}  // namespace

SelectionScore CheckpointSelection::score_of(const agent::GatePolicy& candidate) const {
  return greedy_score(scenarios_, candidate, o_);
}

Status CheckpointSelection::consider(const agent::GatePolicy& policy, int iteration,
                                     const std::string& trained_by) {
  const std::vector<double> thresholds = o_.thresholds.empty() ? std::vector<double>{0.5}
                                                                : o_.thresholds;
  // selection.csv has one row per round: the round's best candidate by the rule.
  BestCandidate round(o_.cost_limit_kb, o_.rule, reference_, o_.tolerance);
  SelectionScore round_score;
  bool any_better = false;
  for (double threshold : thresholds) {
    const agent::GatePolicy candidate = policy.with_greedy_threshold(threshold);
    const SelectionScore score = score_of(candidate);
    if (o_.keep_candidates)
      if (auto st = candidate.save(
              (dir_ / "candidates" / candidate_file_name(iteration, threshold)).string(),
              iteration, trained_by);
          !st)
        return st;
    const bool feasible = best_.feasible(score);
    const bool better = best_.offer(score);
    if (round.offer(score) || threshold == thresholds.front()) round_score = score;
    any_better = any_better || better;
    if (better) {
      if (auto st = candidate.save((dir_ / "best_policy.pb").string(), iteration, trained_by);
          !st)
        return st;
      state_.set_has_best(true);
      state_.set_best_iteration(static_cast<uint32_t>(iteration));
      state_.set_best_feasible(feasible);
      state_.set_best_reward(score.episode_reward);
      state_.set_best_cost_kb(score.kb_per_decision);
      state_.set_best_convergence_frame(score.convergence_frame);
      state_.set_best_transmit_share(score.transmit_share);
      *state_.mutable_best_policy() = candidate.to_proto(iteration, trained_by);
      best_threshold_ = threshold;
    }
    if (thresholds.size() > 1) {
      if (!thresholds_csv_.is_open()) {
        thresholds_csv_.open(dir_ / "selection_thresholds.csv", std::ios::app);
        if (std::filesystem::file_size(dir_ / "selection_thresholds.csv") == 0)
          thresholds_csv_ << "iteration,threshold,convergence_frame,bytes_per_decision,"
                             "converged_share,transmit_share,qualifies,within_reference,best,"
                             "excess,convergence_frames\n";
      }
      thresholds_csv_ << iteration << "," << threshold << "," << score.convergence_frame << ","
                      << 1000 * score.kb_per_decision << "," << score.converged_share << ","
                      << score.transmit_share << "," << (best_.candidate_qualifies(score) ? 1 : 0) << ","
                      << (best_.within_reference(score) ? 1 : 0) << "," << (better ? 1 : 0)
                      << "," << best_.excess(score) << "," << joined(score.convergence_frames)
                      << "\n";
      thresholds_csv_.flush();
    }
  }
  const SelectionScore& score = round_score;
  csv_ << iteration << "," << score.episode_reward << "," << score.convergence_frame << ","
       << 1000 * score.kb_per_decision << "," << (best_.feasible(score) ? 1 : 0) << ","
       << (any_better ? 1 : 0) << "," << score.converged_share << "," << score.transmit_share
       << "," << (best_.candidate_qualifies(score) ? 1 : 0) << "\n";
  csv_.flush();
  return {};
}

}  // namespace tacc::trainer
