// The in-process environment one decision at a time, for a caller outside C++ (the Python
// package, trainer/python): the same frame engine, TDMA channel and agent nodes as run_episode()
// and tacc_channel's virtual nodes, every node's gate external (GateKind::kExternal). The episode
// runs frame by frame up to the next frame in which some agents' computation round ends with
// something to send; there it stops, the caller reads those agents' observations and gives their
// actions, and the frame completes (FrameEngine::begin_frame / finish_frame in between). Frames
// in which nobody decides run without stopping. The safety floor applies as in every gate.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "agent/scenario/scenario.hpp"
#include "channel_emulator/engine/frame_engine.hpp"
#include "channel_emulator/engine/node_host.hpp"
#include "channel_emulator/metrics/episode_metrics.hpp"
#include "channel_emulator/metrics/run_accumulator.hpp"
#include "trainer/env/inprocess.hpp"

namespace tacc::trainer {

// What the frames run by one act() (or by the start) added up to.
struct StepFigures {
  int first_frame = 0;  // the frames run: first_frame..last_frame (none: last < first)
  int last_frame = 0;
  double reward = 0.0;          // the shared reward summed over them
  int64_t bytes = 0;            // granted on the channel
  int slots = 0;                // TDMA slots granted
  int deliveries = 0;           // (message, receiver) deliveries
  int conflicted_tasks = 0;     // after the last of them (eq. 19's numerator)
  double conflict_ratio = 0.0;  // after the last of them (eq. 19)
  std::vector<int> sent_bytes;  // per agent: bytes of the messages it put on the channel
  std::vector<char> forced;     // per agent: the safety floor sent what its action held back
};

struct SteppedOptions {
  uint64_t seed = 1;  // the episode seed (resolution, link model, nodes)
  int frames = 0;     // 0: the scenario's episode_frames
  RewardKind reward = RewardKind::kEq3;
  bool frames_csv = false;  // keep frames.csv's text (RunAccumulator, as tacc_channel writes it)
  // The feature set the agents observe (a policy driving them must read the same set).
  agent::FeatureSet feature_set = agent::kLatestFeatureSet;
  // The news-fits rule (agent/gate/gate.hpp): news that fits the last frame's free slots is
  // sent without asking, so such agents are not among deciding(); a policy file with the rule
  // (GatePolicy::news_fits) is deployed so.
  bool news_fits = false;
};

class SteppedEpisode {
 public:
  // `scenario` resolved; copied. Runs up to the first decision.
  SteppedEpisode(const agent::Scenario& scenario, const SteppedOptions& options);

  bool done() const { return !waiting_; }
  // The agents that decide in the current frame (ascending); empty once the episode is over.
  const std::vector<int>& deciding() const { return waiting_ ? host_->deciding() : none_; }
  int frame() const { return engine_->frame(); }  // the current (or last) frame
  int frames() const { return engine_->frames(); }
  const agent::Observation& observation(int agent) const {
    return host_->node(agent).pending_observation();
  }
  // Completes the current frame, transmit[k] the action of deciding()[k] (sizes must match:
  // invalid_argument otherwise), then runs up to the next decision or the end.
  Status act(const std::vector<bool>& transmit);
  // What the frames run by the last act() (or by the start, up to the first decision) added up to.
  const StepFigures& figures() const { return figures_; }
  // The episode's figures so far (as run_episode returns them at the end; decisions left empty).
  EpisodeOutcome outcome() const;
  // frames.csv's text so far (with its header); empty unless options.frames_csv.
  const std::string& frames_csv() const { return csv_; }
  const agent::Scenario& scenario() const { return *scenario_; }

 private:
  void finish_frame();
  void run_to_decision();

  std::unique_ptr<const agent::Scenario> scenario_;
  SteppedOptions options_;
  std::unique_ptr<channel::VirtualHost> host_;
  std::unique_ptr<channel::FrameEngine> engine_;
  std::unique_ptr<channel::EpisodeMetrics> metrics_;
  std::unique_ptr<channel::RunAccumulator> accumulator_;
  std::string csv_;
  StepFigures figures_;
  idl::FrameRecord record_;  // the frame just finished
  bool waiting_ = false;  // in a frame, between begin_frame and finish_frame
  const std::vector<int> none_;
  double reward_sum_ = 0.0;
  double last_ratio_ = 0.0;
};

// The episode figures of `metrics` after `frames` frames, into `out` (all but decisions, reward
// and mean_reward): shared by run_environment() and SteppedEpisode.
void fill_outcome(const channel::EpisodeMetrics& metrics, int frames, double last_conflict_ratio,
                  EpisodeOutcome& out);

}  // namespace tacc::trainer
