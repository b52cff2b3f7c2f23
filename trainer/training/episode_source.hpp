// Where a training iteration's episodes come from: this process (InProcessEpisodes, episodes on
// threads) or agents elsewhere (RemoteEpisodes, over one or several actor-learner deployments
// such as trainer/dds's DdsActorLearner). Both give the same experience for the same seeds and
// policy.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "agent/common/status.hpp"
#include "agent/gate/gate_policy.hpp"
#include "trainer/env/episode_scenarios.hpp"
#include "trainer/env/inprocess.hpp"
#include "trainer/training/run_files.hpp"

namespace tacc::trainer {

// Experience lost on the way to the learner (training.csv's experience_* columns).
struct ExperienceLosses {
  int64_t gaps = 0;     // decisions whose sequence number never arrived
  int64_t missing = 0;  // decisions an episode end announced that did not arrive
  int64_t invalid = 0;  // malformed, foreign, stale or mis-numbered samples
};

// DIR/swarms.csv (tacc_trainer --mode dds --swarms K, K > 1): per iteration and swarm, that
// swarm's experience counters so far in this process (as training.csv's experience_* columns).
inline constexpr const char* kSwarmsCsvHeader =
    "iteration,swarm,domain,episodes,decisions,gaps,missing,repeats,invalid\n";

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
  virtual std::string closing_note() const { return ""; }  // one note a line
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

// Episodes hosted by K actor-learner deployments (swarms), each running its episodes one after
// another, the swarms in parallel (one thread each; K = 1: this thread). `Learner` has
//   Status publish_policy(const agent::GatePolicy&, uint64_t version);
//   Result<EpisodeOutcome> run_episode(uint64_t episode_seed, int episode_index, RewardKind);
//   const Counters& counters() const;  // decisions, episodes, gaps, missing, repeats, invalid
//   int domain() const;                // only with K > 1 (named in the notes and swarms.csv)
// Iteration i publishes the policy as version i + 1 to every swarm, then episode e (seed
// training_episode_seed(seed, i, e), index e) runs on swarm e mod K: the experience is the
// in-process one with the same episodes per iteration, whatever K. A stop request abandons the
// iteration; a failed swarm stops the others after their episode under way, and its error (the
// lowest failed swarm's, "swarm s: ..." when K > 1) ends it.
template <typename Learner>
class RemoteEpisodes final : public EpisodeSource {
 public:
  RemoteEpisodes(std::unique_ptr<Learner> learner, uint64_t seed, RewardKind reward,
                 const std::atomic<bool>* stop)
      : seed_(seed), reward_(reward), stop_(stop) {
    learners_.push_back(std::move(learner));
  }
  RemoteEpisodes(std::vector<std::unique_ptr<Learner>> learners, uint64_t seed, RewardKind reward,
                 const std::atomic<bool>* stop)
      : learners_(std::move(learners)), seed_(seed), reward_(reward), stop_(stop) {}

  Status run_iteration(const agent::GatePolicy& policy, int iteration,
                       std::vector<EpisodeOutcome>& episodes) override {
    const int k = swarms();
    std::vector<Status> results(k);
    for (int s = 0; s < k && results[0].ok(); ++s)
      if (Status st = learners_[s]->publish_policy(policy, static_cast<uint64_t>(iteration) + 1);
          !st)
        results[0] = k == 1 ? st : st.error().with_context("swarm " + std::to_string(s));
    std::atomic<bool> failed{!results[0].ok()};
    const int n = static_cast<int>(episodes.size());
    auto run_swarm = [&](int s) {
      for (int e = s; e < n && !failed && !stopped(); e += k) {
        auto ep = learners_[s]->run_episode(training_episode_seed(seed_, iteration, e), e, reward_);
        if (ep) {
          episodes[e] = std::move(*ep);
        } else {
          results[s] = k == 1 ? Status(ep.error())
                              : Status(ep.error().with_context("swarm " + std::to_string(s)));
          failed = true;
        }
      }
    };
    if (k == 1) {
      run_swarm(0);
    } else {
      // A thread that cannot start (std::system_error: the user's thread limit) fails the
      // iteration: the swarms under way stop after their episode and are joined first.
      std::vector<std::thread> threads;
      threads.reserve(static_cast<size_t>(k));
      Status started;
      for (int s = 0; s < k; ++s) {
        try {
          threads.push_back(start_thread_(s, [&run_swarm, s] { run_swarm(s); }));
        } catch (const std::exception& e) {
          failed = true;
          started = Error::unavailable("swarm " + std::to_string(s) +
                                       ": cannot start its thread: " + e.what());
          break;
        }
      }
      for (auto& t : threads) t.join();
      if (!started) return started;
    }
    if (stopped()) return Error::interrupted("interrupted");
    for (const Status& st : results)
      if (!st) return st;
    if (k > 1 && swarms_csv_.is_open()) {
      for (int s = 0; s < k; ++s) {
        const auto& c = learners_[s]->counters();
        swarms_csv_ << iteration + 1 << ',' << s << ',' << learners_[s]->domain() << ','
                    << c.episodes << ',' << c.decisions << ',' << c.gaps << ',' << c.missing << ','
                    << c.repeats << ',' << c.invalid << '\n';
      }
      swarms_csv_.flush();
    }
    return {};
  }
  // The counters of every swarm summed.
  ExperienceLosses losses() const override {
    const SwarmCounters c = total();
    return {c.gaps, c.missing, c.invalid};
  }
  std::string progress_note() const override {
    const SwarmCounters c = total();
    std::string note =
        "  experience gaps " + std::to_string(c.gaps) + " missing " + std::to_string(c.missing);
    if (swarms() == 1) return note;
    std::string gaps, missing;
    for (const auto& l : learners_) {
      gaps += " " + std::to_string(l->counters().gaps);
      missing += " " + std::to_string(l->counters().missing);
    }
    return note + " (per swarm: gaps" + gaps + ", missing" + missing + ")";
  }
  // The total line, and with K > 1 a line per swarm.
  std::string closing_note() const override {
    std::string note = "experience over DDS: " + describe(total());
    if (swarms() > 1) {
      note += " (" + std::to_string(swarms()) + " swarms)";
      for (int s = 0; s < swarms(); ++s)
        note += "\n  swarm " + std::to_string(s) + " (DDS domain " +
                std::to_string(learners_[s]->domain()) +
                "): " + describe(counters_of(learners_[s]->counters()));
    }
    return note;
  }
  // With K > 1, every iteration appends each swarm's counters so far (since this process
  // started) to `csv` (kSwarmsCsvHeader's columns): fresh, a new file; resuming after iteration
  // `start`, the rows after it are cut first, whatever K (a run of K > 1 resumed with K = 1
  // keeps the rows up to the checkpoint and adds none). Errors: I/O, corruption (a file that is
  // not one).
  Status record_swarms(const std::filesystem::path& csv, bool resuming, int start) {
    std::error_code ec;
    const bool append = resuming && std::filesystem::exists(csv, ec);
    if (append)
      if (auto rows = cut_rows_after(csv, start, true); !rows) return rows.error();
    if (swarms() == 1) return {};
    swarms_csv_.open(csv, append ? std::ios::app : std::ios::trunc);
    if (!append) swarms_csv_ << kSwarmsCsvHeader;
    if (!swarms_csv_) return Error::io_error(csv.string() + ": cannot write");
    return {};
  }
  int swarms() const { return static_cast<int>(learners_.size()); }
  Learner& learner(int swarm = 0) { return *learners_[swarm]; }
  // How swarm s's thread is started with K > 1 (std::thread by default): a starter may wrap
  // `work` or throw as std::thread's constructor does.
  using ThreadStarter = std::function<std::thread(int swarm, std::function<void()> work)>;
  void set_thread_starter(ThreadStarter starter) { start_thread_ = std::move(starter); }

 private:
  struct SwarmCounters {
    int64_t decisions = 0, episodes = 0, gaps = 0, missing = 0, repeats = 0, invalid = 0;
  };
  template <typename Counters>
  static SwarmCounters counters_of(const Counters& c) {
    return {c.decisions, c.episodes, c.gaps, c.missing, c.repeats, c.invalid};
  }
  SwarmCounters total() const {
    SwarmCounters t;
    for (const auto& l : learners_) {
      const SwarmCounters c = counters_of(l->counters());
      t.decisions += c.decisions;
      t.episodes += c.episodes;
      t.gaps += c.gaps;
      t.missing += c.missing;
      t.repeats += c.repeats;
      t.invalid += c.invalid;
    }
    return t;
  }
  static std::string describe(const SwarmCounters& c) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "%lld decisions in %lld episodes; %lld gaps, %lld missing, %lld repeats, "
                  "%lld invalid",
                  static_cast<long long>(c.decisions), static_cast<long long>(c.episodes),
                  static_cast<long long>(c.gaps), static_cast<long long>(c.missing),
                  static_cast<long long>(c.repeats), static_cast<long long>(c.invalid));
    return text;
  }
  bool stopped() const { return stop_ && stop_->load(); }
  std::vector<std::unique_ptr<Learner>> learners_;
  uint64_t seed_;
  RewardKind reward_;
  const std::atomic<bool>* stop_;
  std::ofstream swarms_csv_;
  ThreadStarter start_thread_ = [](int, std::function<void()> work) {
    return std::thread(std::move(work));
  };
};

}  // namespace tacc::trainer
