// The channel emulator's frame loop: the environment of one swarm episode.
//
// Frame f: every live node gets its Downlink (what was delivered to it during f - 1) and
// answers with its Uplink for f; the engine checks each uplink (a malformed one is dropped and
// counted, and never touches another node's state), queues the offered messages, grants TDMA
// slots, decides every (message, receiver) delivery with the link model, and emits the frame's
// record. A live node that does not answer is marked down (virtual clock) or counted as missing
// (realtime clock). Deterministic in (scenario, seed) whatever hosts the nodes.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <vector>

#include "agent/scenario/scenario.hpp"
#include "channel_emulator/engine/node_host.hpp"
#include "channel_emulator/medium/link_model.hpp"
#include "channel_emulator/medium/tdma_scheduler.hpp"
#include "idl/run_record.pb.h"

namespace tacc::channel {

struct EngineOptions {
  uint64_t seed = 1;
  uint32_t episode = 0;
  int frames = 0;  // 0: the scenario's episode_frames
  // Virtual clock: a node missing the barrier is marked down. Realtime: missing answers are
  // only counted, and a node is marked down after this many consecutive misses.
  bool mark_down_on_first_miss = true;
  int realtime_misses_before_down = 0;  // 0: never
};

// The reception share each node's feedback carries (agent::ChannelFeedback::reception_share): a
// node's neighbours are the agents it received from in the last kNeighbourWindowFrames frames (the
// window of the gate's observation); per frame, the counts of their grants and of those the node
// received are added to the counts before, weighted by kReceptionDecay.
inline constexpr int kNeighbourWindowFrames = agent::kObservationWindowFrames;
inline constexpr double kReceptionDecay = 0.9;

class FrameEngine {
 public:
  FrameEngine(const agent::Scenario& scenario, const EngineOptions& options,
              std::vector<std::unique_ptr<NodeHost>> hosts);

  // Runs one frame (frames are 1-based and consecutive); returns its record. The same as
  // begin_frame() then finish_frame(): begin_frame() starts the next frame and hands every host
  // its downlinks (NodeHost::send), finish_frame() collects the uplinks and completes the frame.
  // A caller may act on the hosts in between (the Python environment gives its virtual nodes
  // their gate actions there, trainer/env/stepped.hpp).
  idl::FrameRecord step();
  void begin_frame();
  idl::FrameRecord finish_frame();
  // The same into `rec` (cleared first): a caller that keeps one record for every frame reuses
  // its memory (the emulation loop).
  void step(idl::FrameRecord* rec);
  void finish_frame(idl::FrameRecord* rec);
  int frame() const { return frame_; }
  int frames() const { return frames_; }
  bool done() const { return frame_ >= frames_; }
  bool is_down(int node) const { return down_[node]; }
  // For realtime runs: the lag of the frame about to be recorded.
  void set_lag(double lag_s) { lag_s_ = lag_s; }

 private:
  const agent::Scenario& scenario_;
  EngineOptions options_;
  std::vector<std::unique_ptr<NodeHost>> hosts_;
  TdmaScheduler tdma_;
  LinkModel link_;
  int frame_ = 0;
  int frames_ = 0;
  std::vector<bool> down_;
  std::vector<int> consecutive_misses_;
  std::vector<Downlink> next_downlinks_;
  double lag_s_ = 0.0;
  // Per frame, kept for their memory.
  CollectResult got_;
  std::vector<int> granted_to_, delivered_from_;
  // The reception share of each receiver (ChannelFeedback::reception_share): [r * n + s] the last
  // frame r received from s (0: never), and the averaged counts of r's neighbours' grants and of
  // those r received.
  std::vector<int> heard_at_;
  std::vector<double> neighbour_grants_, neighbour_received_;
  std::vector<int> grants_now_, received_now_;
  std::vector<TdmaGrant> grants_;
  // Per sender, the messages queued in tdma_ (the same order: FIFO, whole messages), each
  // decoded once when its uplink was checked and then shared by its receivers.
  std::vector<std::deque<std::shared_ptr<const agent::WireMessage>>> queued_;
};

}  // namespace tacc::channel
