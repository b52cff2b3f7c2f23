// Where a training iteration's episodes come from: this process (InProcessEpisodes, episodes on
// threads) or agents elsewhere (RemoteEpisodes, over any actor-learner deployment such as
// trainer/dds's DdsActorLearner). Both give the same experience for the same seeds and policy.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "agent/common/status.hpp"
#include "agent/gate/gate_policy.hpp"
#include "trainer/env/episode_scenarios.hpp"
#include "trainer/env/inprocess.hpp"

namespace tacc::trainer {

// Experience lost on the way to the learner (training.csv's experience_* columns).
struct ExperienceLosses {
  int64_t gaps = 0;     // decisions whose sequence number never arrived
  int64_t missing = 0;  // decisions an episode end announced that did not arrive
  int64_t invalid = 0;  // malformed, foreign, stale or mis-numbered samples
};

class EpisodeSource {
 public:
  virtual ~EpisodeSource() = default;
  // Runs episode e = 0..episodes.size()-1 of iteration `iteration` (0-based) under `policy`, with
  // seed training_episode_seed(seed, iteration, e), into episodes[e]. Errors: interrupted (a stop
  // was requested: the iteration is abandoned), anything else is a failure of the run.
  virtual Status run_iteration(const agent::GatePolicy& policy, int iteration,
                               std::vector<EpisodeOutcome>& episodes) = 0;
  // Losses so far (none in process).
  virtual ExperienceLosses losses() const { return {}; }
  // Appended to every progress line, and the run's closing line ("": none).
  virtual std::string progress_note() const { return ""; }
  virtual std::string closing_note() const { return ""; }
};

// Episodes of the frame engine in this process, on `threads` threads. A stop request does not cut
// an iteration short.
class InProcessEpisodes final : public EpisodeSource {
 public:
  // Every episode on `scenario`.
  InProcessEpisodes(const idl::Scenario& scenario, uint64_t seed, int threads, RewardKind reward);
  // Each episode on its own scenario (a family's draw for the episode's seed).
  InProcessEpisodes(EpisodeScenarios scenarios, uint64_t seed, int threads, RewardKind reward);
  Status run_iteration(const agent::GatePolicy& policy, int iteration,
                       std::vector<EpisodeOutcome>& episodes) override;

 private:
  EpisodeScenarios scenarios_;
  uint64_t seed_;
  int threads_;
  RewardKind reward_;
};

// Episodes hosted by an actor-learner deployment, one after another. `Learner` has
//   Status publish_policy(const agent::GatePolicy&, uint64_t version);
//   Result<EpisodeOutcome> run_episode(uint64_t episode_seed, int episode_index, RewardKind);
//   const Counters& counters() const;  // decisions, episodes, gaps, missing, repeats, invalid
// Iteration i publishes the policy as version i + 1. A stop request abandons the iteration.
template <typename Learner>
class RemoteEpisodes final : public EpisodeSource {
 public:
  RemoteEpisodes(std::unique_ptr<Learner> learner, uint64_t seed, RewardKind reward,
                 const std::atomic<bool>* stop)
      : learner_(std::move(learner)), seed_(seed), reward_(reward), stop_(stop) {}

  Status run_iteration(const agent::GatePolicy& policy, int iteration,
                       std::vector<EpisodeOutcome>& episodes) override {
    Status st = learner_->publish_policy(policy, static_cast<uint64_t>(iteration) + 1);
    const int n = static_cast<int>(episodes.size());
    for (int e = 0; e < n && st.ok() && !stopped(); ++e) {
      auto ep = learner_->run_episode(training_episode_seed(seed_, iteration, e), e, reward_);
      if (ep)
        episodes[e] = std::move(*ep);
      else
        st = ep.error();
    }
    if (stopped()) return Error::interrupted("interrupted");
    return st;
  }
  ExperienceLosses losses() const override {
    const auto& c = learner_->counters();
    return {c.gaps, c.missing, c.invalid};
  }
  std::string progress_note() const override {
    const auto& c = learner_->counters();
    return "  experience gaps " + std::to_string(c.gaps) + " missing " + std::to_string(c.missing);
  }
  std::string closing_note() const override {
    const auto& c = learner_->counters();
    char text[256];
    std::snprintf(text, sizeof text,
                  "experience over DDS: %lld decisions in %lld episodes; %lld gaps, %lld missing, "
                  "%lld repeats, %lld invalid",
                  static_cast<long long>(c.decisions), static_cast<long long>(c.episodes),
                  static_cast<long long>(c.gaps), static_cast<long long>(c.missing),
                  static_cast<long long>(c.repeats), static_cast<long long>(c.invalid));
    return text;
  }
  Learner& learner() { return *learner_; }

 private:
  bool stopped() const { return stop_ && stop_->load(); }
  std::unique_ptr<Learner> learner_;
  uint64_t seed_;
  RewardKind reward_;
  const std::atomic<bool>* stop_;
};

}  // namespace tacc::trainer
