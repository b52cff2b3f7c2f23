// What the live view shows, kept as the frames arrive: the scene (map, obstacles, interference
// zones, UAVs, tasks, the TDMA frame's size) once from the record's header, then one JSON
// snapshot per frame (each UAV's current path and bundle, the TDMA grants, the deliveries, who is
// down) and the curves' points (frames.csv's conflicts, bytes, deliveries and losses).
//
// The frame loop writes (on_header/on_frame/on_end: a lock held only to append strings built
// before it), any number of server threads read. A reader that falls behind is not queued for:
// next_update() hands it the newest snapshot and every curve point it has not had yet, so a slow
// browser skips frames of the map but never loses a point of the curves, and what the feed keeps
// is bounded by the run's frames, whatever the readers do.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "channel_emulator/record/frame_observer.hpp"

namespace tacc::channel {

enum class LiveMode { kLive, kReplay };
const char* to_string(LiveMode m);  // "live" | "replay"

class LiveFeed : public FrameObserver {
 public:
  explicit LiveFeed(LiveMode mode);

  void on_header(const idl::RecordHeader& header) override;
  void on_frame(const idl::FrameRecord& frame, const std::string& csv_row) override;
  void on_end() override;

  // {"mode":..,"frames":planned,"recorded":N,"done":bool}.
  std::string state() const;
  // The scene's JSON; nullopt before the header.
  std::optional<std::string> scene() const;
  // Frame n's snapshot (1-based); nullopt if not recorded (yet).
  std::optional<std::string> frame(int n) const;
  // The curves' points from index `from` on, a JSON array of
  // [frame, conflicted_tasks, conflict_ratio, bytes, deliveries, link_losses].
  std::string points(std::size_t from) const;

  // What a server-sent-events reader that has had `seen` frames is sent next.
  struct Update {
    std::string data;   // {"frame":<newest snapshot>,"points":[the points after `seen`]}
    int frames = 0;     // frames covered: the reader's new `seen`
    bool done = false;  // the run is over and this is its last frame
  };
  // Waits up to `timeout` for a frame after `seen` (or the end): the update, or nullopt (nothing
  // new, or close() was called). Never holds the lock while the caller writes.
  std::optional<Update> next_update(int seen, std::chrono::milliseconds timeout) const;
  bool done() const;
  // Wakes every waiting reader for good (the server is stopping).
  void close();

 private:
  std::string points_locked(std::size_t from) const;

  const LiveMode mode_;
  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  std::optional<std::string> scene_;
  int planned_frames_ = 0;
  std::vector<std::string> frames_;  // snapshots, frames_[n - 1] is frame n
  std::vector<std::string> points_;  // one JSON array per frame
  bool done_ = false, closed_ = false;
  // The frame loop's own state (not shared): each node's last reported path and bundle, and
  // whether it is down.
  int agents_ = 0;
  std::vector<std::vector<uint32_t>> path_, bundle_;
  std::vector<bool> down_;
};

}  // namespace tacc::channel
