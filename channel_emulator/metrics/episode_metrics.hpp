// The paper's metrics of one episode, from its frame records, computed in one place for every
// consumer: the channel's run summary and frames.csv (RunAccumulator, tacc_channel and
// tacc_replay) and the trainer's environment (its reward and episode figures).
//
// Ground truth counts the bundles of live nodes only: a node marked down (FrameRecord.went_down)
// is gone with its bundle and path (its tasks count as unassigned); the others' conflicts are what
// is left. Uplinks of nodes already down, or naming no node of the scenario, are ignored.
#pragma once

#include <cstdint>
#include <vector>

#include "agent/scenario/scenario.hpp"
#include "channel_emulator/metrics/allocation_metrics.hpp"
#include "channel_emulator/metrics/ground_truth.hpp"
#include "idl/run_record.pb.h"

namespace tacc::channel {

// One frame's figures.
struct FrameMetrics {
  FrameTruth truth;      // conflicts (eq. 19) and the shared reward (eq. 3-4) after the frame
  int64_t bytes = 0;     // granted this frame (eq. 20's numerator)
  bool changed = false;  // a live node's bundle or path changed, or a node went down
};

class EpisodeMetrics {
 public:
  // `episode_frames`: the episode's length (t* of a censored episode).
  EpisodeMetrics(const agent::Scenario& scenario, int episode_frames);

  // Adds the next frame (frames in order, from 1).
  const FrameMetrics& add(const idl::FrameRecord& frame);

  int num_agents() const { return static_cast<int>(down_.size()); }
  bool down(int node) const { return down_[node]; }
  const std::vector<int>& bundle(int node) const { return bundles_[node]; }
  const std::vector<int>& path(int node) const { return paths_[node]; }
  // Frame of the last change of the allocation (0 if none).
  int settled_step() const { return settled_step_; }
  // t*, total bytes and the overhead per step (eq. 20-21) so far.
  const ConvergenceTracker& convergence() const { return tracker_; }
  // eq. 19 averaged over the frames added so far.
  double mean_conflict_ratio() const;
  // The allocation of the live nodes now: conflicts, reward J (eq. 1), unassigned and late tasks.
  AllocationQuality allocation() const;

 private:
  const agent::Scenario& scenario_;
  GroundTruth truth_;
  ConvergenceTracker tracker_;
  std::vector<std::vector<int>> bundles_, paths_;  // live nodes' latest
  std::vector<bool> down_;
  FrameMetrics last_;
  int frames_ = 0;
  int settled_step_ = 0;
  double conflict_ratio_sum_ = 0.0;
};

}  // namespace tacc::channel
